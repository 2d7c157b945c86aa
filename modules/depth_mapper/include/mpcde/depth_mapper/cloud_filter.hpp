// Point-cloud filtering for the depth mapper.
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

// The centroid of the points in each voxel (it lies in its voxel), in z, y, x order of the
// voxels, keeping only voxels with at least MIN_NEIGHBOURS occupied voxels among their 26
// neighbours: isolated returns (flying pixels, specks) go. MIN_NEIGHBOURS 0 keeps every voxel.
// The voxels and their order are pcl::VoxelGrid's (its float arithmetic), and so is each centroid
// but for rounding: the sum goes in the points' order, where PCL's follows its sort, which leaves
// the order of a voxel's points to chance. Throws std::invalid_argument for a point 2^30 voxels or
// more from the corner.
std::vector<Eigen::Vector3f> voxel_filter(const std::vector<Eigen::Vector3f>& points,
                                          const VoxelLattice& lattice, int min_neighbours);

}  // namespace mpcde::depth_mapper
