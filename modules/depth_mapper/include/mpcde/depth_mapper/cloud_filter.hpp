// Point-cloud filtering for the depth mapper. PCL stays behind this header: only
// cloud_filter.cpp includes it (its headers compile slowly and pull in Boost and FLANN).
#pragma once

#include <Eigen/Core>

#include <vector>

namespace mpcde::depth_mapper {

// Cubes of edge size_m, one of them with its minimum corner at `corner`: give the map's
// geometry so that each voxel is exactly one map cell.
struct VoxelLattice {
  double size_m = 0.1;
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();
};

// The centroid of the points in each voxel (pcl::VoxelGrid; it lies in its voxel), keeping only
// voxels with at least MIN_NEIGHBOURS occupied voxels among their 26 neighbours: isolated returns
// (flying pixels, specks) go. MIN_NEIGHBOURS 0 keeps every voxel.
std::vector<Eigen::Vector3f> voxel_filter(const std::vector<Eigen::Vector3f>& points,
                                          const VoxelLattice& lattice, int min_neighbours);

}  // namespace mpcde::depth_mapper
