#include "mpcde/depth_mapper/cloud_filter.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <stdexcept>

namespace mpcde::depth_mapper {
namespace {

// Voxels in z, then y, then x order: the order of the map's cells and of PCL's output.
bool voxel_before(const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
  if (a.z() != b.z()) return a.z() < b.z();
  if (a.y() != b.y()) return a.y() < b.y();
  return a.x() < b.x();
}

// The points of one voxel: ORDER[first, first + count).
struct Group {
  Eigen::Vector3i voxel;
  int first, count;
};

}  // namespace

std::vector<Eigen::Vector3f> voxel_filter(const std::vector<Eigen::Vector3f>& points,
                                          const VoxelLattice& lattice, int min_neighbours) {
  if (points.empty()) return {};
  // The voxel of a point as pcl::VoxelGrid finds it: shifted so that the lattice's corner is at
  // zero (in float), times the inverse of the leaf size (in float), floored.
  const Eigen::Vector3f offset = lattice.corner.cast<float>();
  const float inverse = 1.0f / float(lattice.size_m);
  const int n = int(points.size());
  std::vector<Eigen::Vector3i> voxel(points.size());
  Eigen::Vector3i lo = Eigen::Vector3i::Constant(INT_MAX), hi = Eigen::Vector3i::Constant(INT_MIN);
  for (int p = 0; p < n; ++p) {
    const Eigen::Vector3f q = points[std::size_t(p)] - offset;
    for (int axis = 0; axis < 3; ++axis) {
      const float c = std::floor(q[axis] * inverse);
      if (!(std::abs(c) < float(1 << 30))) {
        throw std::invalid_argument("voxel_filter: a point not within 2^30 voxels of the lattice's corner");
      }
      voxel[std::size_t(p)][axis] = int(c);
    }
    lo = lo.cwiseMin(voxel[std::size_t(p)]);
    hi = hi.cwiseMax(voxel[std::size_t(p)]);
  }

  // The points in voxel order, each voxel's in their given order: a counting sort over the
  // points' bounding box of voxels (a depth image's points span a few hundred thousand), or
  // where that box is large for the points, a sort.
  const Eigen::Array3d extent = (hi - lo).cast<double>().array() + 1;
  const bool counted = extent.prod() <= 16.0 * n + 65536;
  const int64_t nx = int64_t(extent.x()), ny = int64_t(extent.y());
  auto key = [&](const Eigen::Vector3i& v) {
    return (v.x() - lo.x()) + nx * ((v.y() - lo.y()) + ny * int64_t(v.z() - lo.z()));
  };
  std::vector<int> order(points.size()), start;  // start[key]: where the key's points begin
  if (counted) {
    start.assign(std::size_t(extent.prod()) + 1, 0);
    for (const Eigen::Vector3i& v : voxel) ++start[std::size_t(key(v)) + 1];
    for (std::size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
    std::vector<int> next(start.begin(), start.end() - 1);
    for (int p = 0; p < n; ++p) order[std::size_t(next[std::size_t(key(voxel[std::size_t(p)]))]++)] = p;
  } else {
    for (int p = 0; p < n; ++p) order[std::size_t(p)] = p;
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return voxel_before(voxel[std::size_t(a)], voxel[std::size_t(b)]);
    });
  }
  std::vector<Group> groups;
  for (int i = 0; i < n;) {
    const Eigen::Vector3i& v = voxel[std::size_t(order[std::size_t(i)])];
    int end = i + 1;
    while (end < n && voxel[std::size_t(order[std::size_t(end)])] == v) ++end;
    groups.push_back({v, i, end - i});
    i = end;
  }

  auto occupied = [&](const Eigen::Vector3i& v) {
    if ((v.array() < lo.array()).any() || (v.array() > hi.array()).any()) return false;
    if (counted) {
      const std::size_t k = std::size_t(key(v));
      return start[k + 1] > start[k];
    }
    const auto it = std::lower_bound(groups.begin(), groups.end(), v, [](const Group& g, const Eigen::Vector3i& w) {
      return voxel_before(g.voxel, w);
    });
    return it != groups.end() && it->voxel == v;
  };
  std::vector<Eigen::Vector3f> kept;
  kept.reserve(groups.size());
  for (const Group& g : groups) {
    if (min_neighbours > 0) {
      int neighbours = 0;
      for (int dz = -1; dz <= 1; ++dz) {
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            neighbours += (dx || dy || dz) && occupied(g.voxel + Eigen::Vector3i(dx, dy, dz));
          }
        }
      }
      if (neighbours < min_neighbours) continue;
    }
    // The centroid as PCL sums it, in float, of the shifted points.
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (int i = g.first; i < g.first + g.count; ++i) sum += points[std::size_t(order[std::size_t(i)])] - offset;
    kept.push_back(sum / float(g.count) + offset);
  }
  return kept;
}

}  // namespace mpcde::depth_mapper
