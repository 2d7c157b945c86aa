#include "mpcde/depth_mapper/cloud_filter.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace mpcde::depth_mapper {

std::vector<Eigen::Vector3f> voxel_filter(const std::vector<Eigen::Vector3f>& points,
                                          const VoxelLattice& lattice, int min_neighbours) {
  if (points.empty()) return {};
  // PCL's voxels have corners at whole multiples of the leaf size: shift the points so that the
  // lattice's corner falls on one (coordinates near zero also keep float precision).
  const Eigen::Vector3f offset = lattice.corner.cast<float>();
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3f q = p - offset;
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const float leaf = float(lattice.size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  grid.setSaveLeafLayout(min_neighbours > 0);  // the voxel -> centroid table, for neighbours
  pcl::PointCloud<pcl::PointXYZ> centroids;
  grid.filter(centroids);

  std::vector<Eigen::Vector3f> kept;
  kept.reserve(centroids.size());
  if (min_neighbours <= 0) {
    for (const pcl::PointXYZ& c : centroids) kept.push_back(c.getVector3fMap() + offset);
    return kept;
  }
  // The voxel -> centroid table over the points' bounding box, -1 for empty voxels.
  const std::vector<int> layout = grid.getLeafLayout();
  const Eigen::Vector3i lowest = grid.getMinBoxCoordinates(), count = grid.getNrDivisions();
  const Eigen::Vector3i stride = grid.getDivisionMultiplier();
  for (const pcl::PointXYZ& c : centroids) {
    const Eigen::Vector3i voxel = grid.getGridCoordinates(c.x, c.y, c.z) - lowest;
    int occupied = 0;
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i n = voxel + Eigen::Vector3i(dx, dy, dz);
          if ((n.array() < 0).any() || (n.array() >= count.array()).any()) continue;
          occupied += layout[n.dot(stride)] >= 0;
        }
      }
    }
    if (occupied - 1 >= min_neighbours) kept.push_back(c.getVector3fMap() + offset);  // not itself
  }
  return kept;
}

}  // namespace mpcde::depth_mapper
