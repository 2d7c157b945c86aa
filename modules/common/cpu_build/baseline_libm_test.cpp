#include "mpcde/cpu_build/baseline_libm.hpp"

#include "mpcde/test_support/command.hpp"
#include "mpcde/test_support/oldest_cpu.hpp"

#include <gtest/gtest.h>

using mpcde::cpu_build::tunables_for_baseline_libm;

TEST(BaselineLibm, TheTunablesMaskFmaAndFma4AndKeepWhatElseTheySay) {
  EXPECT_EQ(tunables_for_baseline_libm(nullptr), "glibc.cpu.hwcaps=-FMA,-FMA4");
  EXPECT_EQ(tunables_for_baseline_libm(""), "glibc.cpu.hwcaps=-FMA,-FMA4");
  EXPECT_EQ(tunables_for_baseline_libm("glibc.malloc.arena_max=2"),
            "glibc.malloc.arena_max=2:glibc.cpu.hwcaps=-FMA,-FMA4");
  EXPECT_EQ(tunables_for_baseline_libm("glibc.cpu.hwcaps=-AVX2:glibc.malloc.arena_max=2"),
            "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4:glibc.malloc.arena_max=2");
  EXPECT_EQ(tunables_for_baseline_libm("glibc.cpu.hwcaps=-FMA"), "glibc.cpu.hwcaps=-FMA,-FMA4");
  // glibc keeps a tunable's last value: that is the one to add to.
  EXPECT_EQ(tunables_for_baseline_libm("glibc.cpu.hwcaps=-FMA,-FMA4:glibc.cpu.hwcaps=-AVX"),
            "glibc.cpu.hwcaps=-FMA,-FMA4:glibc.cpu.hwcaps=-AVX,-FMA,-FMA4");
  EXPECT_EQ(tunables_for_baseline_libm("glibc.cpu.hwcaps=-FMA4,-AVX,-FMA"), std::nullopt);
  EXPECT_EQ(tunables_for_baseline_libm("glibc.cpu.hwcaps=-FMA4,-FMA:glibc.malloc.arena_max=2"), std::nullopt);
}

// A program that calls use_baseline_libm() gets from libm what the oldest x86-64 CPU gets; one
// that does not gets other bits on a CPU with fused multiply-adds (so the battery of functions
// sees the difference the restart removes).
TEST(BaselineLibm, AProgramComputesAsTheOldestCpuDoes) {
  const std::string battery = LIBM_BATTERY;
  const auto here = mpcde::testing::run_command(battery);
  const auto oldest = mpcde::testing::run_command(std::string(mpcde::testing::kAsOnTheOldestCpu) + battery);
  ASSERT_EQ(here.exit_code, 0) << here.output;
  ASSERT_EQ(oldest.exit_code, 0) << oldest.output;
  EXPECT_EQ(here.output, oldest.output);
  EXPECT_NE(here.output.find("atan2"), std::string::npos) << here.output;

  __builtin_cpu_init();
  if (!__builtin_cpu_supports("fma")) GTEST_SKIP() << "this CPU has no FMA: libm has one build to run here";
  const auto as_started = mpcde::testing::run_command("env -u GLIBC_TUNABLES " + battery + " --as-started");
  ASSERT_EQ(as_started.exit_code, 0) << as_started.output;
  EXPECT_NE(as_started.output, oldest.output);
}
