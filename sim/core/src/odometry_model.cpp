#include "mpcde/sim/odometry_model.hpp"

#include "mpcde/runtime/messages.hpp"

#include <cmath>

namespace mpcde::sim {

OdometryModel::OdometryModel(OdometrySpec spec, uint64_t seed) : spec_(spec), rng_(seed) {}

double OdometryModel::normal() {
  // Box-Muller on the raw 64-bit stream: the same numbers with every standard library.
  const double u1 = (double(rng_() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = double(rng_() >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

odometry_t OdometryModel::measure(const QuadrotorState& truth, int64_t utime, double dt_s) {
  const double drift_step = spec_.drift_mps * std::sqrt(std::max(dt_s, 0.0));
  for (int i = 0; i < 3; ++i) bias_[i] += drift_step * normal();
  odometry_t odom{};
  odom.utime = utime;
  Eigen::Vector3d position = truth.position + bias_;
  for (int i = 0; i < 3; ++i) position[i] += spec_.position_noise_m * normal();
  odom.pose = make_pose(position, truth.attitude);
  for (int i = 0; i < 3; ++i) {
    odom.velocity[i] = truth.velocity[i] + spec_.velocity_noise_mps * normal();
    odom.angular_velocity[i] = truth.angular_velocity_body[i];
  }
  // What an estimator would claim: white noise plus the drift's expected growth, not the bias
  // itself (that is the truth's to know).
  elapsed_s_ += std::max(dt_s, 0.0);
  const double variance = spec_.position_noise_m * spec_.position_noise_m +
                          spec_.drift_mps * spec_.drift_mps * elapsed_s_;
  for (int i = 0; i < 9; ++i) odom.position_covariance[i] = (i % 4 == 0) ? variance : 0.0;
  return odom;
}

}  // namespace mpcde::sim
