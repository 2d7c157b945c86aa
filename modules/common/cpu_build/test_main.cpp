// The main of every test program (mpcde_add_test): the tests compute on libm's baseline code, as
// the programs they test do, so that what passes here passes on any x86-64 CPU.
#include "mpcde/cpu_build/baseline_libm.hpp"

#include <gtest/gtest.h>

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
