// Root-mean-square position and velocity errors of a filter against truth, accumulated sample by
// sample: shared by the simulated and the log-replay evaluations so both score alike.
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace mpcde::tracker {

class ErrorAccumulator {
 public:
  void add(const Eigen::Vector3d& position_error, const Eigen::Vector3d& velocity_error) {
    position_se_ += position_error.squaredNorm();
    velocity_se_ += velocity_error.squaredNorm();
    position_errors_.push_back(position_error.norm());
  }
  long samples() const { return long(position_errors_.size()); }
  // NaN without samples.
  double position_rmse() const { return std::sqrt(position_se_ / double(samples())); }
  double velocity_rmse() const { return std::sqrt(velocity_se_ / double(samples())); }
  // The Q-quantile (0 <= Q <= 1) of the position error's norm, NaN without samples: a few large
  // errors can decide an RMSE, not a median.
  double position_quantile(double q) const {
    if (position_errors_.empty()) return NAN;
    std::vector<double> sorted = position_errors_;
    const auto k = sorted.begin() + std::ptrdiff_t(q * double(sorted.size() - 1) + 0.5);
    std::nth_element(sorted.begin(), k, sorted.end());
    return *k;
  }

 private:
  double position_se_ = 0, velocity_se_ = 0;
  std::vector<double> position_errors_;  // m, norms
};

}  // namespace mpcde::tracker
