// Turns a drone's true state into the odometry its own estimator would report: white noise on
// position and velocity plus a slowly drifting position bias, standing for visual-inertial
// odometry. Deterministic for a given seed.
#pragma once

#include "mpcde/odometry_t.hpp"
#include "mpcde/sim/quadrotor.hpp"
#include "mpcde/sim/scenario.hpp"

#include <random>

namespace mpcde::sim {

class OdometryModel {
 public:
  OdometryModel(OdometrySpec spec, uint64_t seed);
  // The estimate at UTIME; DT_S is the time since the previous call (drives the drift).
  odometry_t measure(const QuadrotorState& truth, int64_t utime, double dt_s);
  const Eigen::Vector3d& bias() const { return bias_; }

 private:
  double normal();

  OdometrySpec spec_;
  std::mt19937_64 rng_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
  double elapsed_s_ = 0;
};

}  // namespace mpcde::sim
