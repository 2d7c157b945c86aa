#include "mpcde/depth_mapper/mapper.hpp"

#include "mpcde/depth_mapper/cloud_filter.hpp"

#include <algorithm>
#include <stdexcept>

namespace mpcde::depth_mapper {
namespace {

// Only the part of a ray inside the window matters: a point beyond the window moves to half a
// cell past where its ray leaves the window (false when the ray misses the window). This also
// keeps the voxel grid's box, and its leaf table, no larger than the window.
bool bring_to_window(const local_map::GridGeometry& window, const Eigen::Vector3d& origin,
                     Eigen::Vector3f& point) {
  const Eigen::Vector3d p = point.cast<double>();
  if (window.contains(window.cell_of(p))) return true;
  const auto inside = local_map::segment_inside(window, origin, p);
  if (!inside) return false;
  const double length = (p - origin).norm();
  const double t = std::min(1.0, inside->second + 0.5 * window.resolution / length);
  point = (origin + t * (p - origin)).cast<float>();
  return true;
}

}  // namespace

Mapper::Mapper(const MapperSettings& settings)
    : settings_(settings), window_(settings.window, settings.model) {
  if (!(settings.max_range_m > 0) || !(settings.no_return_clear_m >= 0) ||
      settings.outlier_min_neighbours < 0 || settings.outlier_min_neighbours > 26) {
    throw std::invalid_argument(
        "mapper: needs max_range_m > 0, no_return_clear_m >= 0 and outlier_min_neighbours in "
        "[0, 26]");
  }
}

void Mapper::integrate(const DepthImage& image) {
  const int w = image.width, h = image.height;
  const float nearest = float(image.min_range_m), sensor_max = float(image.max_range_m);
  const float farthest = std::min(sensor_max, float(settings_.max_range_m));
  const float clear_depth = std::min(float(settings_.no_return_clear_m), farthest);

  // No return: 0, NaN, negative or beyond the sensor's range. A return nearer than its minimum
  // range is neither integrated nor a no-return: something is close there.
  no_return_.resize(std::size_t(w) * h);
  for (int p = 0; p < w * h; ++p) {
    no_return_[p] = !(image.depth_m[p] > 0) || image.depth_m[p] > sensor_max;
  }
  auto surrounded_by_no_returns = [&](int u, int v) {
    for (int y = std::max(v - 1, 0); y <= std::min(v + 1, h - 1); ++y) {
      for (int x = std::max(u - 1, 0); x <= std::min(u + 1, w - 1); ++x) {
        if (!no_return_[y * w + x]) return false;
      }
    }
    return true;
  };

  const Eigen::Matrix3f rotation = image.camera_to_world.linear().cast<float>();
  const Eigen::Vector3f origin = image.camera_to_world.translation().cast<float>();
  column_x_.resize(w);
  row_y_.resize(h);
  for (int u = 0; u < w; ++u) column_x_[u] = float((u + 0.5 - image.cx) / image.fx);
  for (int v = 0; v < h; ++v) row_y_[v] = float((v + 0.5 - image.cy) / image.fy);
  returns_.clear();
  clears_.clear();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      // The pixel's ray scaled to unit z-depth, in the world frame.
      const Eigen::Vector3f ray = rotation * Eigen::Vector3f(column_x_[u], row_y_[v], 1.0f);
      const float z = image.depth_m[v * w + u];
      if (no_return_[v * w + u]) {
        if (clear_depth > 0 && surrounded_by_no_returns(u, v)) {
          clears_.push_back(origin + clear_depth * ray);
        }
      } else if (z > farthest) {
        clears_.push_back(origin + farthest * ray);  // a return beyond what is integrated
      } else if (z >= nearest) {
        returns_.push_back(origin + z * ray);
      }
    }
  }

  const local_map::GridGeometry& window = window_.geometry();
  const Eigen::Vector3d camera = image.camera_to_world.translation();
  for (std::vector<Eigen::Vector3f>* points : {&returns_, &clears_}) {
    std::size_t kept = 0;
    for (Eigen::Vector3f p : *points) {
      // A finite image can still make points of no number (a ray of extreme intrinsics in float):
      // those are no returns (found by fuzzing).
      if (p.allFinite() && bring_to_window(window, camera, p)) (*points)[kept++] = p;
    }
    points->resize(kept);
  }
  const VoxelLattice lattice{window.resolution, window.origin};
  window_.integrate(camera,
                    voxel_filter(returns_, lattice, settings_.outlier_min_neighbours),
                    voxel_filter(clears_, lattice, 0));
}

local_map::LocalMap Mapper::local_map(double inflation_radius_m) const {
  return local_map::LocalMap(window_.geometry(), window_.states(), inflation_radius_m);
}

}  // namespace mpcde::depth_mapper
