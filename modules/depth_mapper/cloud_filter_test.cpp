#include "mpcde/depth_mapper/cloud_filter.hpp"

#include <gtest/gtest.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <random>

using namespace mpcde::depth_mapper;

namespace {

// Map cells of 0.1 m centred on the lattice: corners at -0.05 + 0.1 n.
const VoxelLattice kLattice{0.1, Eigen::Vector3d(-0.05, -0.05, -0.05)};

// The reference: pcl::VoxelGrid's centroids (its voxels have corners at whole multiples of the
// leaf, so the points are shifted by the lattice's corner), then, by brute force over them, those
// with MIN_NEIGHBOURS others among the 26 voxels around; with the points in each.
struct Reference {
  std::vector<Eigen::Vector3f> centroids;
  std::vector<int> points;
};
Reference pcl_reference(const std::vector<Eigen::Vector3f>& points, const VoxelLattice& lattice,
                        int min_neighbours) {
  const Eigen::Vector3f offset = lattice.corner.cast<float>();
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3f q = p - offset;
    cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const float leaf = float(lattice.size_m);
  grid.setLeafSize(leaf, leaf, leaf);
  pcl::PointCloud<pcl::PointXYZ> centroids;
  grid.filter(centroids);
  std::vector<Eigen::Vector3i> voxels;
  for (const pcl::PointXYZ& c : centroids) voxels.push_back(grid.getGridCoordinates(c.x, c.y, c.z));
  Reference out;
  for (std::size_t i = 0; i < voxels.size(); ++i) {
    int neighbours = 0;
    for (std::size_t j = 0; j < voxels.size(); ++j) {
      neighbours += j != i && (voxels[j] - voxels[i]).cwiseAbs().maxCoeff() <= 1;
    }
    if (neighbours < min_neighbours) continue;
    out.centroids.push_back(centroids[i].getVector3fMap() + offset);
    out.points.push_back(int(std::count_if(cloud->begin(), cloud->end(), [&](const pcl::PointXYZ& q) {
      return grid.getGridCoordinates(q.x, q.y, q.z) == voxels[i];
    })));
  }
  return out;
}

// Equal to the reference voxel for voxel, in order; the centroids to float rounding, and to the
// bit where a voxel holds one or two points (a sum of two is the same either way round).
void expect_as_pcl(const std::vector<Eigen::Vector3f>& points, const VoxelLattice& lattice,
                   int min_neighbours, const std::string& what) {
  const std::vector<Eigen::Vector3f> got = voxel_filter(points, lattice, min_neighbours);
  const Reference want = pcl_reference(points, lattice, min_neighbours);
  ASSERT_EQ(got.size(), want.centroids.size()) << what;
  for (std::size_t i = 0; i < got.size(); ++i) {
    const Eigen::Vector3f& c = want.centroids[i];
    ASSERT_LE((got[i] - c).cwiseAbs().maxCoeff(), 1e-5f * (1 + c.norm())) << what << " voxel " << i;
    if (want.points[i] <= 2) {
      ASSERT_EQ(got[i], c) << what << " voxel " << i;
    }
  }
}

}  // namespace

TEST(CloudFilter, TheVoxelsOrderAndCentroidsOfPclsVoxelGrid) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0, 1);
  // What a depth image gives: walls and a floor seen from a camera, points bunched in voxels.
  std::vector<Eigen::Vector3f> scene;
  for (int i = 0; i < 6000; ++i) {
    const float a = unit(rng), b = unit(rng);
    switch (i % 3) {
      case 0: scene.emplace_back(3.0f + 0.02f * unit(rng), -2 + 4 * a, 3 * b); break;
      case 1: scene.emplace_back(-1 + 4 * a, 1.7f, 3 * b); break;
      default: scene.emplace_back(-1 + 4 * a, -2 + 4 * b, 0.01f * unit(rng)); break;
    }
  }
  for (int min_neighbours : {0, 2, 5}) expect_as_pcl(scene, kLattice, min_neighbours, "scene");
  // Points on the voxels' faces: which voxel they fall in is PCL's float arithmetic.
  std::vector<Eigen::Vector3f> faces;
  for (int i = -20; i <= 20; ++i) faces.emplace_back(0.05f + 0.1f * i, -0.05f, 0.1f * i - 0.05f);
  expect_as_pcl(faces, kLattice, 0, "faces");
  // Far apart for their number: the sort rather than the count.
  std::vector<Eigen::Vector3f> sparse;
  for (int i = 0; i < 300; ++i) sparse.emplace_back(400 * unit(rng), 400 * unit(rng), 0.3f * (i % 4));
  for (int min_neighbours : {0, 1}) expect_as_pcl(sparse, kLattice, min_neighbours, "sparse");
  expect_as_pcl(scene, VoxelLattice{0.25, Eigen::Vector3d(0.3, -0.7, 1.1)}, 2, "another lattice");
}

TEST(CloudFilter, RefusesAPointTooFarToIndex) {
  EXPECT_THROW(voxel_filter({{0, 0, 0}, {1e30f, 0, 0}}, kLattice, 0), std::invalid_argument);
  // 2^30 voxels from the corner is too far already: the box's side would not fit an int.
  const VoxelLattice unit{1.0, Eigen::Vector3d::Zero()};
  EXPECT_THROW(voxel_filter({{0, 0, 0}, {-1073741824.0f, 0, 0}}, unit, 0), std::invalid_argument);
  EXPECT_EQ(voxel_filter({{0, 0, 0}, {-1073741760.0f, 0, 0}}, unit, 0).size(), 2u);
}

TEST(CloudFilter, OneCentroidPerMapCell) {
  const std::vector<Eigen::Vector3f> points = {
      {0.04f, 0.0f, 0.0f}, {-0.04f, 0.01f, 0.0f},  // cell (0, 0, 0), across a PCL leaf boundary
      {0.06f, 0.0f, 0.0f}, {0.14f, 0.0f, 0.0f}};   // cell (1, 0, 0)
  std::vector<Eigen::Vector3f> centroids = voxel_filter(points, kLattice, 0);
  ASSERT_EQ(centroids.size(), 2u);
  std::sort(centroids.begin(), centroids.end(),
            [](const auto& a, const auto& b) { return a.x() < b.x(); });
  EXPECT_NEAR(centroids[0].x(), 0.0f, 1e-6);
  EXPECT_NEAR(centroids[0].y(), 0.005f, 1e-6);
  EXPECT_NEAR(centroids[1].x(), 0.1f, 1e-6);
  EXPECT_TRUE(voxel_filter({}, kLattice, 2).empty());
}

TEST(CloudFilter, DropsReturnsWithTooFewNeighbours) {
  std::vector<Eigen::Vector3f> points;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) points.emplace_back(3.0f, 0.1f * i, 0.1f * j);  // a patch of wall
  }
  points.emplace_back(1.5f, 0.2f, 0.2f);  // a speck in mid-air
  points.emplace_back(3.0f, 0.8f, 0.2f);  // and one two cells off the patch's edge
  const auto kept = voxel_filter(points, kLattice, 2);
  EXPECT_EQ(kept.size(), 25u);
  for (const auto& p : kept) EXPECT_NEAR(p.x(), 3.0f, 1e-6);
  EXPECT_EQ(voxel_filter(points, kLattice, 0).size(), points.size());  // filter off
  EXPECT_EQ(voxel_filter(points, kLattice, 4).size(), 21u);  // the patch's corners have 3
}
