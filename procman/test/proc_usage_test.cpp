#include "mpcde/procman/proc_usage.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

using namespace mpcde::procman;

TEST(procman_usage, ParsesCpuTicksPastAnAwkwardCommandName) {
  // The name "(a b) c" holds spaces and a ')'; utime (field 14) 150 and stime (15) 50.
  EXPECT_EQ(parse_stat_cpu_ticks("1234 ((a b) c) S 1 2 3 4 5 6 7 8 9 10 150 50 7 8 20 0 1 0"), 200u);
  EXPECT_EQ(parse_stat_cpu_ticks("1234 (short) S 1 2"), std::nullopt);
  EXPECT_EQ(parse_stat_cpu_ticks("garbage"), std::nullopt);
}

TEST(procman_usage, ParsesResidentPages) {
  EXPECT_EQ(parse_statm_resident_pages("1000 250 100 10 0 300 0\n"), 250);
  EXPECT_EQ(parse_statm_resident_pages(""), std::nullopt);
}

TEST(procman_usage, ReadsALiveProcessAndNotAGoneOne) {
  const auto self = read_proc_sample(getpid());
  ASSERT_TRUE(self);
  EXPECT_GT(self->rss_bytes, 0);
  EXPECT_EQ(read_proc_sample(0x7fffffff), std::nullopt);  // above any pid_max
}

TEST(procman_usage, CpuPercentIsOverTheLastPeriodOfTheSameProcess) {
  const auto t0 = UsageMeter::Clock::time_point(std::chrono::seconds(100));
  const auto ticks_per_s = uint64_t(sysconf(_SC_CLK_TCK));
  UsageMeter meter;
  meter.record(42, {1000, 4096}, t0);
  EXPECT_FLOAT_EQ(meter.cpu_percent(), 0.0f) << "one sample has no period";
  EXPECT_EQ(meter.rss_bytes(), 4096);
  meter.record(42, {1000 + ticks_per_s, 8192}, t0 + std::chrono::seconds(2));
  EXPECT_FLOAT_EQ(meter.cpu_percent(), 50.0f);
  EXPECT_EQ(meter.rss_bytes(), 8192);
  meter.record(43, {5, 4096}, t0 + std::chrono::seconds(3));
  EXPECT_FLOAT_EQ(meter.cpu_percent(), 0.0f) << "a new process starts a new measurement";
  meter.sample(0, t0 + std::chrono::seconds(4));
  EXPECT_FLOAT_EQ(meter.cpu_percent(), 0.0f);
  EXPECT_EQ(meter.rss_bytes(), 0);
}
