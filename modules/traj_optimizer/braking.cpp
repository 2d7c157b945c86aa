#include "mpcde/traj_optimizer/braking.hpp"

#include <algorithm>
#include <cmath>

namespace mpcde::traj_optimizer {
namespace {

constexpr double kShortestStop = 0.5;  // s: even from rest, settle the acceleration gently
constexpr int kSamples = 256;  // the peak between samples is at most 1e-4 higher

struct Peaks {
  double speed = 0, acceleration = 0;
};

Peaks peaks(const trajectory::PolynomialTrajectory& trajectory) {
  Peaks peak;
  for (int i = 0; i <= kSamples; ++i) {
    const trajectory::FlatState s = trajectory.at(trajectory.duration() * i / kSamples);
    peak.speed = std::max(peak.speed, s.velocity.norm());
    peak.acceleration = std::max(peak.acceleration, s.acceleration.norm());
  }
  return peak;
}

}  // namespace

trajectory::PolynomialTrajectory braking_trajectory(const BoundaryState& start,
                                                    double max_acceleration, int64_t start_utime,
                                                    const Eigen::Vector3d& displacement,
                                                    double max_velocity) {
  // From (p, v, 0) to (p + v T / 2, 0, 0) the minimum-jerk quintic is p + v T (s - s^3 + s^4 / 2),
  // s = t / T, whose deceleration peaks at 1.5 |v| / T: T = 1.5 |v| / a_max just meets the limit.
  // An initial acceleration or a displacement needs longer; the loop stretches T until the limits
  // hold (a displacement's speed falls as 1 / T, its acceleration as 1 / T^2).
  double duration = std::max(kShortestStop, 1.5 * start.velocity.norm() / max_acceleration);
  // No stop can start with less than the acceleration or speed it starts with.
  const double limit = std::max(max_acceleration, start.acceleration.norm());
  const double speed_limit = std::max(max_velocity, start.velocity.norm());
  Minco minco;
  trajectory::PolynomialTrajectory stop;
  for (int attempt = 0; attempt < 50; ++attempt) {
    BoundaryState rest;
    rest.position = start.position + 0.5 * duration * start.velocity + displacement;
    minco.set_boundary(start, rest, 1);
    minco.generate(Eigen::Matrix3Xd(3, 0), Eigen::VectorXd::Constant(1, duration));
    stop = minco.to_trajectory(start_utime);
    const Peaks peak = peaks(stop);
    if (peak.acceleration <= limit * (1 + 1e-6) && peak.speed <= speed_limit * (1 + 1e-6)) break;
    duration *= std::max({1.05, std::sqrt(peak.acceleration / limit), peak.speed / speed_limit});
  }
  return stop;
}

}  // namespace mpcde::traj_optimizer
