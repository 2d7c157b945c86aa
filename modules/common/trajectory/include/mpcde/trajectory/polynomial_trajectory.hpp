// A piecewise-polynomial trajectory as the traj_optimizer publishes it (polynomial_trajectory_t):
// the one class every consumer (flight bridge, yaw planner, optimiser) evaluates it with.
#pragma once

#include "mpcde/polynomial_trajectory_t.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace mpcde::trajectory {

struct FlatState {
  Eigen::Vector3d position, velocity, acceleration, jerk;
};

class PolynomialTrajectory {
 public:
  static constexpr int kCoefficients = 6;  // quintic pieces (MINCO, s = 3)
  using Coefficients = Eigen::Matrix<double, 3, kCoefficients>;  // axis x power (ascending)

  PolynomialTrajectory() = default;
  PolynomialTrajectory(int64_t start_utime, std::vector<double> durations,
                       std::vector<Coefficients> pieces);
  // Checks the message (finite, positive durations, at least one piece); nullopt and WHY if not.
  static std::optional<PolynomialTrajectory> from_message(const polynomial_trajectory_t& msg,
                                                          std::string* why);
  polynomial_trajectory_t to_message(int64_t utime, int64_t trajectory_id) const;

  bool empty() const { return durations_.empty(); }
  int64_t start_utime() const { return start_utime_; }
  double duration() const { return total_; }
  int64_t end_utime() const;
  // State T seconds after the start, clamped to [0, duration()] (at rest past the end only if the
  // trajectory itself ends at rest).
  FlatState at(double t) const;
  FlatState at_utime(int64_t utime) const;
  const std::vector<double>& durations() const { return durations_; }
  const std::vector<Coefficients>& pieces() const { return pieces_; }

 private:
  int64_t start_utime_ = 0;
  std::vector<double> durations_;
  std::vector<Coefficients> pieces_;
  double total_ = 0;
};

}  // namespace mpcde::trajectory
