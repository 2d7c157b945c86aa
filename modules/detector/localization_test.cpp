#include "mpcde/detector/localization.hpp"
#include "mpcde/detector/nearest_in_time.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mpcde::detector;

namespace {

constexpr int kDepthWidth = 160, kDepthHeight = 120;  // half the RGB resolution, as in simulation
const PinholeIntrinsics kRgb{320, 240, 175, 216, 160, 120};

struct DepthImage {
  std::vector<float> depth = std::vector<float>(kDepthWidth * kDepthHeight, 0.0f);
  float& at(int i, int j) { return depth[std::size_t(j) * kDepthWidth + i]; }
  DepthView view() const { return {depth.data(), kDepthWidth, kDepthHeight}; }
};

// An RGB box centred on depth pixel (i, j), HALF_WIDTH x HALF_HEIGHT RGB pixels each side.
ImageBox box_around(int i, int j, float half_width, float half_height) {
  const float u = 2 * i + 1.0f, v = 2 * j + 1.0f;
  return {u - half_width, v - half_height, u + half_width, v + half_height, 0.9f, 0};
}

}  // namespace

TEST(MedianDepth, RejectsInvalidPixelsAndOutliers) {
  DepthImage d;
  for (int j = 49; j <= 51; ++j) {
    for (int i = 79; i <= 81; ++i) d.at(i, j) = 3.0f + 0.01f * (i - 80);
  }
  d.at(80, 50) = std::numeric_limits<float>::quiet_NaN();
  d.at(79, 49) = 0;
  d.at(81, 51) = 0.4f;  // a reflection
  const auto median = median_depth_at_centre(d.view(), box_around(80, 50, 20, 20), 320, 240);
  ASSERT_TRUE(median);
  EXPECT_NEAR(*median, 3.0f, 0.011f);

  DepthImage empty;
  EXPECT_FALSE(median_depth_at_centre(empty.view(), box_around(80, 50, 20, 20), 320, 240));
}

TEST(MedianDepth, ThinBoxIgnoresTheBackgroundAboveAndBelow) {
  DepthImage d;
  for (int i = 70; i <= 90; ++i) {
    d.at(i, 49) = d.at(i, 51) = 8.0f;  // background
    d.at(i, 50) = 4.5f;                // a drone seen edge-on, one depth pixel tall
  }
  const auto median = median_depth_at_centre(d.view(), box_around(80, 50, 10, 1), 320, 240);
  ASSERT_TRUE(median);
  EXPECT_FLOAT_EQ(*median, 4.5f);
}

TEST(Locate, BackProjectsAndMovesIntoTheWorld) {
  DepthImage d;
  const int i = 100, j = 30;
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) d.at(i + di, j + dj) = 2.0f;
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(1, -2, 1.5);
  LocalizerConfig config;
  config.body_half_depth_m = 0.05;
  const ImageBox box = box_around(i, j, 15, 5);
  const auto drone = locate(box, kRgb, d.view(), pose, config);
  ASSERT_TRUE(drone);

  const Eigen::Vector3d pixel_ray((box.centre_u() - kRgb.cx) / kRgb.fx, (box.centre_v() - kRgb.cy) / kRgb.fy, 1);
  const Eigen::Vector3d expected_c = 2.0 * pixel_ray + 0.05 * pixel_ray.normalized();
  EXPECT_NEAR((drone->position - pose * expected_c).norm(), 0, 1e-9);
  EXPECT_FLOAT_EQ(drone->depth_m, 2.0f);

  // Back in the camera frame: range sigma along the ray, lateral sigma across it.
  const Eigen::Matrix3d cov_c = pose.linear().transpose() * drone->covariance * pose.linear();
  const Eigen::Vector3d ray = pixel_ray.normalized();
  const double range_sigma = config.depth_sigma_m + config.depth_sigma_per_m2 * 4;
  const double lateral_sigma = config.lateral_sigma_m + config.lateral_sigma_px * 2 / (0.5 * (kRgb.fx + kRgb.fy));
  EXPECT_NEAR(ray.dot(cov_c * ray), range_sigma * range_sigma, 1e-12);
  const Eigen::Vector3d across = ray.cross(Eigen::Vector3d::UnitX()).normalized();
  EXPECT_NEAR(across.dot(cov_c * across), lateral_sigma * lateral_sigma, 1e-12);
  EXPECT_TRUE(drone->covariance.isApprox(drone->covariance.transpose()));
}

TEST(Locate, CovarianceGrowsWithDepthAndUnrangedBoxesAreDropped) {
  DepthImage near, far;
  near.at(80, 60) = 1.0f;
  far.at(80, 60) = 4.0f;
  const ImageBox box = box_around(80, 60, 4, 2);
  const auto a = locate(box, kRgb, near.view(), Eigen::Isometry3d::Identity(), {});
  const auto b = locate(box, kRgb, far.view(), Eigen::Isometry3d::Identity(), {});
  ASSERT_TRUE(a && b);
  EXPECT_GT(b->covariance.trace(), 4 * a->covariance.trace());

  const ImageBox elsewhere = box_around(20, 20, 4, 2);
  EXPECT_FALSE(locate(elsewhere, kRgb, near.view(), Eigen::Isometry3d::Identity(), {}));
  EXPECT_EQ(locate_all({box, elsewhere}, kRgb, near.view(), Eigen::Isometry3d::Identity(), {}).size(), 1u);
}

TEST(NearestInTime, PicksTheClosestWithinTheGapAndForgetsTheOldest) {
  NearestInTime<int> buffer(3);
  buffer.push(0, 10);
  buffer.push(66'000, 11);
  buffer.push(133'000, 12);
  ASSERT_TRUE(buffer.nearest(40'000, 50'000));
  EXPECT_EQ(*buffer.nearest(40'000, 50'000), 11);
  EXPECT_EQ(*buffer.nearest(99'500, 50'000), 12);  // a tie goes to the newer
  EXPECT_EQ(buffer.nearest(300'000, 50'000), nullptr);
  buffer.push(200'000, 13);
  EXPECT_EQ(buffer.nearest(0, 50'000), nullptr);  // forgotten
  EXPECT_EQ(*buffer.nearest(190'000, 50'000), 13);
}
