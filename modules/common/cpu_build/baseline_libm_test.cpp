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
// that does not, or cannot restart, gets other bits on a CPU where glibc takes its FMA builds (so
// the battery of functions sees the difference the restart removes).
TEST(BaselineLibm, AProgramComputesAsTheOldestCpuDoes) {
  const std::string battery = LIBM_BATTERY, plain = mpcde::testing::kAsAUserStartsIt;
  const auto here = mpcde::testing::run_command(plain + battery);
  const auto oldest = mpcde::testing::run_command(std::string(mpcde::testing::kAsOnTheOldestCpu) + battery);
  ASSERT_EQ(here.exit_code, 0) << here.output;
  ASSERT_EQ(oldest.exit_code, 0) << oldest.output;
  EXPECT_EQ(here.output, oldest.output);
  EXPECT_NE(here.output.find("atan2"), std::string::npos) << here.output;

  // Started through the loader, the program cannot restart: it says so and goes on.
  const auto through_loader = mpcde::testing::run_command(plain + "/lib64/ld-linux-x86-64.so.2 " + battery);
  ASSERT_EQ(through_loader.exit_code, 0) << through_loader.output;
  EXPECT_NE(through_loader.output.find("started through the dynamic loader, it cannot restart itself: its "
                                       "floating-point results may differ on another CPU"),
            std::string::npos)
      << through_loader.output;

  __builtin_cpu_init();
  const bool fma_builds = (__builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2")) ||
                          __builtin_cpu_supports("fma4");
  if (!fma_builds) GTEST_SKIP() << "glibc takes no FMA builds on this CPU: libm has one build to run here";
  const auto as_started = mpcde::testing::run_command(plain + battery + " --as-started");
  ASSERT_EQ(as_started.exit_code, 0) << as_started.output;
  EXPECT_NE(as_started.output, oldest.output);
  EXPECT_NE(through_loader.output.substr(through_loader.output.find('\n') + 1), oldest.output);
}
