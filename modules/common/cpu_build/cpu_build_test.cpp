#include "mpcde/cpu_build/cpu_build.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <stdexcept>

using namespace mpcde::cpu_build;

TEST(CpuBuild, TheEnvironmentPicksABuildThisCpuRunsOrFailsClearly) {
  const std::vector<Build> here = builds_here();
  ASSERT_EQ(here.front(), Build::kBaseline);
  ::unsetenv("MPCDE_KERNELS");
  EXPECT_EQ(chosen_build(), here.back());
  for (Build b : here) {
    ::setenv("MPCDE_KERNELS", build_name(b).c_str(), 1);
    EXPECT_EQ(chosen_build(), b);
  }
  ::setenv("MPCDE_KERNELS", "avx1024", 1);
  try {
    chosen_build();
    ADD_FAILURE() << "an unknown build was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("MPCDE_KERNELS=avx1024: not a kernel build this CPU runs (baseline"),
              std::string::npos)
        << e.what();
  }
  ::unsetenv("MPCDE_KERNELS");
}
