#include "mpcde/trajectory/polynomial_trajectory.hpp"

#include "mpcde/runtime/messages.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace mpcde::trajectory {

PolynomialTrajectory::PolynomialTrajectory(int64_t start_utime, std::vector<double> durations,
                                           std::vector<Coefficients> pieces)
    : start_utime_(start_utime),
      durations_(std::move(durations)),
      pieces_(std::move(pieces)),
      total_(std::accumulate(durations_.begin(), durations_.end(), 0.0)) {}

std::optional<PolynomialTrajectory> PolynomialTrajectory::from_message(
    const polynomial_trajectory_t& msg, std::string* why) {
  if (msg.num_pieces < 1 || int(msg.pieces.size()) != msg.num_pieces) {
    *why = "trajectory without pieces";
    return std::nullopt;
  }
  std::vector<double> durations;
  std::vector<Coefficients> pieces;
  for (const trajectory_piece_t& p : msg.pieces) {
    if (!(p.duration_s > 0) || !std::isfinite(p.duration_s) || p.duration_s > 3600) {
      *why = "trajectory piece with a duration outside (0, 3600] s";
      return std::nullopt;
    }
    Coefficients c;
    for (int a = 0; a < 3; ++a) {
      for (int j = 0; j < kCoefficients; ++j) c(a, j) = p.coefficients[a][j];
    }
    if (!c.allFinite()) {
      *why = "trajectory with non-finite coefficients";
      return std::nullopt;
    }
    durations.push_back(p.duration_s);
    pieces.push_back(c);
  }
  return PolynomialTrajectory(msg.start_utime, std::move(durations), std::move(pieces));
}

polynomial_trajectory_t PolynomialTrajectory::to_message(int64_t utime, int64_t trajectory_id) const {
  polynomial_trajectory_t msg{};
  msg.utime = utime;
  msg.start_utime = start_utime_;
  msg.trajectory_id = trajectory_id;
  std::vector<trajectory_piece_t> pieces(pieces_.size());
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    pieces[k].duration_s = durations_[k];
    for (int a = 0; a < 3; ++a) {
      for (int j = 0; j < kCoefficients; ++j) pieces[k].coefficients[a][j] = pieces_[k](a, j);
    }
  }
  set_array(msg.pieces, msg.num_pieces, pieces);
  return msg;
}

int64_t PolynomialTrajectory::end_utime() const { return start_utime_ + seconds_to_utime(total_); }

FlatState PolynomialTrajectory::at(double t) const {
  FlatState s{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
              Eigen::Vector3d::Zero()};
  if (empty()) return s;
  t = std::clamp(t, 0.0, total_);
  std::size_t k = 0;
  while (k + 1 < durations_.size() && t > durations_[k]) t -= durations_[k++];
  t = std::min(t, durations_[k]);
  // Powers of t and the derivative factors of the natural basis (1, t, ..., t^5).
  double tp[kCoefficients];
  tp[0] = 1;
  for (int j = 1; j < kCoefficients; ++j) tp[j] = tp[j - 1] * t;
  const Coefficients& c = pieces_[k];
  for (int j = 0; j < kCoefficients; ++j) {
    s.position += c.col(j) * tp[j];
    if (j >= 1) s.velocity += c.col(j) * (j * tp[j - 1]);
    if (j >= 2) s.acceleration += c.col(j) * (j * (j - 1) * tp[j - 2]);
    if (j >= 3) s.jerk += c.col(j) * (j * (j - 1) * (j - 2) * tp[j - 3]);
  }
  return s;
}

FlatState PolynomialTrajectory::at_utime(int64_t utime) const {
  return at(utime_to_seconds(utime - start_utime_));
}

}  // namespace mpcde::trajectory
