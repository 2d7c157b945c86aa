#include "mpcde/depth_mapper/cloud_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>

using namespace mpcde::depth_mapper;

namespace {

// Map cells of 0.1 m centred on the lattice: corners at -0.05 + 0.1 n.
const VoxelLattice kLattice{0.1, Eigen::Vector3d(-0.05, -0.05, -0.05)};

}  // namespace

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
