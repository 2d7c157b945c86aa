#include "local_map_field.hpp"

#include <stdexcept>

namespace mpcde::traj_optimizer {
namespace {

depth_mapper::LocalMap rebuild(const local_map_t& msg) {
  // Each side on its own: the product of three hostile sides overflows (found by fuzzing).
  if (msg.size[0] < 1 || msg.size[1] < 1 || msg.size[2] < 1 || msg.num_runs <= 0) {
    throw std::invalid_argument("empty local map (no cells)");
  }
  // LocalMap measures between cell centres, so that a free cell next to an occupied one reads
  // one resolution: inflating by half a cell makes it the distance to the occupied cells' faces.
  return depth_mapper::LocalMap::from_message(msg, 0.5 * msg.resolution_m);
}

}  // namespace

LocalMapField::LocalMapField(const local_map_t& msg) : map_(rebuild(msg)) {
  const depth_mapper::GridGeometry& g = map_.geometry();
  window_.origin = g.origin;
  window_.resolution = g.resolution;
  window_.size = g.size;
}

double LocalMapField::distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const {
  const depth_mapper::DistanceSample sample = map_.obstacle_distance(p);
  if (gradient) *gradient = sample.gradient;
  return sample.distance;
}

bool LocalMapField::is_unknown(const Eigen::Vector3d& p) const {
  return map_.state_at(p) == depth_mapper::CellState::kUnknown;
}

}  // namespace mpcde::traj_optimizer
