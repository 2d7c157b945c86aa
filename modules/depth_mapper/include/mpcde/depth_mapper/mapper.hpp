// The depth mapper's algorithm: depth images to the rolling occupancy window, and the window to
// the shared queryable map. Pure: no I/O, no LCM.
#pragma once

#include "mpcde/local_map/local_map.hpp"
#include "mpcde/depth_mapper/occupancy_window.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace mpcde::depth_mapper {

// A depth image that passed the shell's checks.
struct DepthImage {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;    // pixels; pixel column u covers [u, u + 1)
  double min_range_m = 0, max_range_m = 0;  // the sensor's z-depth limits of a return
  // Optical frame (x right, y down, z forward) to world, at capture.
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();
  // width * height z-depths, row-major; 0, NaN, negative or out of range: no return.
  const float* depth_m = nullptr;
};

struct MapperSettings {
  WindowShape window;
  OccupancyModel model;
  double max_range_m = 5.0;          // z-depth; farther returns only clear space up to it
  double no_return_clear_m = 4.5;    // z-depth cleared along no-return pixels; 0: none
  int outlier_min_neighbours = 2;    // of the 26 cells around a return's, returns needed; 0: none
};

class Mapper {
 public:
  // Throws std::invalid_argument on inconsistent settings.
  explicit Mapper(const MapperSettings& settings);

  // Moves the window (x, y) to be centred on P, keeping the cells that stay inside.
  void centre_on(const Eigen::Vector3d& p) { window_.centre_on(p); }

  // Back-projects the image, filters the points (range limits; one centroid per map cell; returns
  // without enough returns in the cells around dropped) and ray-casts them into the window. A
  // pixel without a return clears its ray up to no_return_clear_m only when its eight neighbours
  // have no return either: sensor dropouts are isolated pixels, open space is not.
  void integrate(const DepthImage& image);

  const OccupancyWindow& window() const { return window_; }
  // The window as the shared map class (its distance fields computed in full).
  local_map::LocalMap local_map(double inflation_radius_m) const;

 private:
  MapperSettings settings_;
  OccupancyWindow window_;
  std::vector<Eigen::Vector3f> returns_, clears_;  // per-frame scratch
  std::vector<uint8_t> no_return_;
  std::vector<float> column_x_, row_y_;  // x / z of each column's pixel centres, y / z of each row's
};

}  // namespace mpcde::depth_mapper
