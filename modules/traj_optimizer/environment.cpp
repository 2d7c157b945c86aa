#include "mpcde/traj_optimizer/environment.hpp"

#include <algorithm>

namespace mpcde::traj_optimizer {

PredictedNeighbour PredictedNeighbour::constant_velocity(const Eigen::Vector3d& position,
                                                         const Eigen::Vector3d& velocity,
                                                         double t_k, double horizon,
                                                         double clearance) {
  PredictedNeighbour neighbour;
  neighbour.clearance = clearance;
  neighbour.position_at = [position, velocity, t_k, horizon](double t, Eigen::Vector3d* v) {
    const double elapsed = t - t_k;
    const bool moving = elapsed > 0 && elapsed < horizon;
    if (v) *v = moving ? velocity : Eigen::Vector3d::Zero();
    return Eigen::Vector3d(position + velocity * std::clamp(elapsed, 0.0, horizon));
  };
  return neighbour;
}

}  // namespace mpcde::traj_optimizer
