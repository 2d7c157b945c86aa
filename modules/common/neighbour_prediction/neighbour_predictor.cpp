#include "mpcde/neighbour_prediction/neighbour_predictor.hpp"

#include <algorithm>
#include <stdexcept>

namespace mpcde::neighbour_prediction {

NeighbourPredictor::NeighbourPredictor(const track_list_t& tracks, double max_horizon_s)
    : utime_(tracks.utime), max_horizon_s_(max_horizon_s) {
  if (!(max_horizon_s > 0)) throw std::invalid_argument("NeighbourPredictor: horizon must be > 0");
  for (const track_t& t : tracks.tracks) {
    if (t.status == track_t::STATUS_TENTATIVE) continue;
    Neighbour n{t.id,
                t.status == track_t::STATUS_UNSEEN,
                t.last_seen_utime,
                Eigen::Map<const Eigen::Vector3d>(t.position),
                Eigen::Map<const Eigen::Vector3d>(t.velocity),
                Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(t.covariance)};
    if (!n.position.allFinite() || !n.velocity.allFinite() || !n.covariance.allFinite()) {
      throw std::invalid_argument("NeighbourPredictor: non-finite state of track " +
                                  std::to_string(t.id));
    }
    neighbours_.push_back(n);
  }
}

double NeighbourPredictor::horizon_s(int64_t utime) const {
  return std::clamp(double(utime - utime_) * 1e-6, 0.0, max_horizon_s_);
}

Eigen::Vector3d NeighbourPredictor::position_at(std::size_t index, int64_t utime) const {
  const Neighbour& n = neighbours_.at(index);
  return n.position + n.velocity * horizon_s(utime);
}

NeighbourPrediction NeighbourPredictor::predict(std::size_t index, int64_t utime) const {
  const Neighbour& n = neighbours_.at(index);
  const double h = horizon_s(utime);
  // Position block of F P F^T with F = [I hI; 0 I].
  const Eigen::Matrix3d pp = n.covariance.topLeftCorner<3, 3>();
  const Eigen::Matrix3d pv = n.covariance.topRightCorner<3, 3>();
  const Eigen::Matrix3d vv = n.covariance.bottomRightCorner<3, 3>();
  return {n.position + n.velocity * h, pp + h * (pv + pv.transpose()) + h * h * vv};
}

}  // namespace mpcde::neighbour_prediction
