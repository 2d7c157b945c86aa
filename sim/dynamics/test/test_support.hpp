// Shared by the sim_dynamics tests. Every suite is instantiated with the prefix "sim_dynamics"
// so that `ctest -R sim_dynamics` selects them.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace mpcde::sim::test {

constexpr double kPi = 3.14159265358979323846;

// The simulator's 1 kHz and 500 Hz, and 100 Hz, the longest step the model is meant for.
inline const auto kSteps = ::testing::Values(0.001, 0.002, 0.01);

inline std::string step_name(const ::testing::TestParamInfo<double>& info) {
  return "dt" + std::to_string(std::lround(info.param * 1000)) + "ms";
}

// Number of steps of DT in DURATION (both s).
inline int steps_in(double duration, double dt) { return int(std::lround(duration / dt)); }

}  // namespace mpcde::sim::test
