#include "mpcde/traj_optimizer/local_map_field.hpp"

#include <stdexcept>

namespace mpcde::traj_optimizer {
namespace {

local_map::LocalMap rebuild(const local_map_t& msg) {
  // Each side on its own: the product of three hostile sides overflows (found by fuzzing).
  if (msg.size[0] < 1 || msg.size[1] < 1 || msg.size[2] < 1 || msg.num_runs <= 0) {
    throw std::invalid_argument("empty local map (no cells)");
  }
  // LocalMap measures between cell centres, so that a free cell next to an occupied one reads
  // one resolution: inflating by half a cell makes it the distance to the occupied cells' faces.
  return local_map::LocalMap::from_message(msg, 0.5 * msg.resolution_m);
}

}  // namespace

LocalMapField::LocalMapField(const local_map_t& msg) : map_(rebuild(msg)) {
  const local_map::GridGeometry& g = map_.geometry();
  window_.origin = g.origin;
  window_.resolution = g.resolution;
  window_.size = g.size;
}

double LocalMapField::distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  const local_map::DistanceSample sample = map_.obstacle_distance(p);
  if (gradient) *gradient = sample.gradient;
  return sample.distance;
}

bool LocalMapField::is_unknown(const Eigen::Vector3d& p) const {
  return map_.state_at(p) == local_map::CellState::kUnknown;
}

}  // namespace mpcde::traj_optimizer
