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

PredictedNeighbour passing_on_the_right(const PredictedNeighbour& neighbour,
                                        const Eigen::Vector3d& own_velocity, double offset,
                                        double full_at_speed) {
  // Its mean velocity over the next second: a prediction's derivative at t = 0 can be that of
  // the held start (constant_velocity reports none at its own t_k).
  const Eigen::Vector3d velocity = neighbour.position_at(1.0, nullptr) - neighbour.position_at(0.0, nullptr);
  const Eigen::Vector2d relative = (own_velocity - velocity).head<2>();
  const double speed = relative.norm();
  if (!(offset > 0) || !(full_at_speed > 0) || !(speed > 0) || !relative.allFinite()) return neighbour;
  const double scale = offset * std::min(1.0, speed / full_at_speed);
  const Eigen::Vector3d shift(-relative.y() / speed * scale, relative.x() / speed * scale, 0.0);
  PredictedNeighbour passed;
  passed.clearance = neighbour.clearance + scale;
  passed.position_at = [inner = neighbour.position_at, shift](double t, Eigen::Vector3d* v) {
    return Eigen::Vector3d(inner(t, v) + shift);
  };
  return passed;
}

double GeofencedField::distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  // Inside the box, the distance to its nearest face; outside, minus the distance to the box.
  const Eigen::Vector3d outside = (min_ - p).cwiseMax(p - max_).cwiseMax(0.0);
  double fence;
  Eigen::Vector3d fence_gradient = Eigen::Vector3d::Zero();
  if (outside.squaredNorm() > 0) {
    fence = -outside.norm();
    // Back towards the box: minus the direction out of it.
    for (int axis = 0; axis < 3; ++axis) {
      if (outside[axis] > 0) fence_gradient[axis] = (p[axis] < min_[axis] ? 1.0 : -1.0) * outside[axis] / -fence;
    }
  } else {
    const Eigen::Vector3d to_min = p - min_, to_max = max_ - p;
    int axis_min, axis_max;
    const double near_min = to_min.minCoeff(&axis_min), near_max = to_max.minCoeff(&axis_max);
    fence = std::min(near_min, near_max);
    if (near_min <= near_max) fence_gradient[axis_min] = 1.0;
    else fence_gradient[axis_max] = -1.0;
  }
  Eigen::Vector3d map_gradient;
  const double obstacle = map_.distance(p, gradient ? &map_gradient : nullptr);
  if (obstacle <= fence) {
    if (gradient) *gradient = map_gradient;
    return obstacle;
  }
  if (gradient) *gradient = fence_gradient;
  return fence;
}

}  // namespace mpcde::traj_optimizer
