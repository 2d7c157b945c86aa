// S_obs, the paper's observed area: the union over a run of the floor cells a camera has seen.
#pragma once

#include "mpcde/sim/camera.hpp"
#include "mpcde/sim/world.hpp"

#include <cstdint>
#include <vector>

namespace mpcde::sim {

class ObservedArea {
 public:
  // A grid of cell_m squares over the x-y extent of bounds (the last row and column may stick
  // out past bounds.max). Throws std::invalid_argument on empty bounds or cell_m <= 0.
  ObservedArea(const Bounds& bounds, double cell_m = 0.1);

  // Marks every cell that counts as seen from this camera pose. A cell counts when its centre c
  // (on the floor plane; heights play no part in the first three rules) is
  //   1. within max_range_m of the camera, horizontally;
  //   2. inside the horizontal field of view about the camera's heading: the angle between c - p
  //      and the optical axis projected on the floor is at most atan((width/2) / fx) (the full
  //      horizontal FoV of an unrolled camera; pitch and roll and the vertical FoV are ignored);
  //   3. outside every obstacle footprint;
  //   4. in line of sight: the horizontal segment from the camera to c at the camera's height
  //      crosses no prism (a prism entirely below or above the camera does not block).
  // p is the camera position; a camera looking straight up or down has no heading and marks nothing.
  // NEWLY_SEEN, if given, receives the (ix, iy) indices of the cells this pose marked first.
  void observe(const World& world, const Eigen::Isometry3d& camera_pose /* optical -> W */,
               const Intrinsics& intrinsics, double max_range_m,
               std::vector<Eigen::Vector2i>* newly_seen = nullptr);

  double area_m2() const;  // cells_marked() * cell_m^2
  int cells_marked() const;
  double cell_m() const;
  // Cells per axis; cell (ix, iy) has its centre at bounds.min + cell_m * (ix + 0.5, iy + 0.5).
  Eigen::Vector2i cells() const { return {nx_, ny_}; }

 private:
  Eigen::Vector2d origin_;  // min corner of the grid
  double cell_m_;
  int nx_, ny_;
  std::vector<uint8_t> seen_;
  int marked_ = 0;
};

}  // namespace mpcde::sim
