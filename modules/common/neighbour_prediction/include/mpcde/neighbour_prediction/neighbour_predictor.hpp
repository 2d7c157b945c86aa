// The planners' view of the neighbours: constant-velocity prediction of each confirmed track of a
// TRACKS message (paper Eq. 12) over a capped horizon (paper reading R7). Consumers link only
// mpcde_neighbour_prediction, not the filter.
#pragma once

#include "mpcde/track_list_t.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace mpcde::neighbour_prediction {

inline constexpr double kDefaultPredictionHorizonS = 1.2;

struct Neighbour {
  int32_t id;
  bool unseen;               // not seen for more than t_hold: treat with inflated clearance
  int64_t last_seen_utime;   // us
  Eigen::Vector3d position;  // m, in W, at the list's utime
  Eigen::Vector3d velocity;  // m/s, in W
  Eigen::Matrix<double, 6, 6> covariance;  // over [p, v]
};

struct NeighbourPrediction {
  Eigen::Vector3d position;             // m, in W
  Eigen::Matrix3d position_covariance;  // m^2, of the prediction (grows with the horizon)
};

class NeighbourPredictor {
 public:
  // The confirmed tracks (ACTIVE, UNSEEN) of TRACKS; tentative ones may be clutter and are left
  // out. Queries beyond MAX_HORIZON_S after tracks.utime are held at that horizon. Throws
  // std::invalid_argument on a non-finite state or a non-positive horizon.
  explicit NeighbourPredictor(const track_list_t& tracks,
                              double max_horizon_s = kDefaultPredictionHorizonS);

  int64_t utime() const { return utime_; }
  const std::vector<Neighbour>& neighbours() const { return neighbours_; }

  // p(t) = p + v (t - t_k) for neighbour INDEX at UTIME, with t - t_k clamped to
  // [0, max horizon]: the planners never extrapolate backwards nor beyond the horizon.
  Eigen::Vector3d position_at(std::size_t index, int64_t utime) const;
  // The same position with its covariance F P F^T (no process noise added).
  NeighbourPrediction predict(std::size_t index, int64_t utime) const;

 private:
  double horizon_s(int64_t utime) const;

  int64_t utime_;
  double max_horizon_s_;
  std::vector<Neighbour> neighbours_;
};

}  // namespace mpcde::neighbour_prediction
