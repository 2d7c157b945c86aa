#include "mpcde/geometry/camera_model.hpp"

#include <gtest/gtest.h>

using mpcde::geometry::CameraModel;
using mpcde::geometry::in_camera_view;

namespace {

// A camera at the origin of a level body facing +x of W.
Eigen::Isometry3d looking_along_x() {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = mpcde::geometry::body_to_optical_rotation();
  return t;
}

Eigen::Vector3d at_bearing(double deg, double distance) {
  const double a = deg * M_PI / 180;
  return {distance * std::cos(a), distance * std::sin(a), 0};
}

}  // namespace

TEST(CameraModel, TheOpticalFrameLooksAlongBodyXWithImageXRightAndYDown) {
  const Eigen::Matrix3d r = mpcde::geometry::body_to_optical_rotation();
  EXPECT_TRUE((r * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));   // forward
  EXPECT_TRUE((r * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));  // right
  EXPECT_TRUE((r * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ()));  // down
  EXPECT_NEAR(r.determinant(), 1, 1e-12);
}

TEST(CameraModel, APointIsInViewInsideTheHorizontalFieldByTheMargin) {
  const CameraModel camera;  // 85 deg wide: edges at +-42.5 deg
  const Eigen::Isometry3d pose = looking_along_x();
  const double margin = 10 * M_PI / 180;
  EXPECT_TRUE(in_camera_view(camera, pose, at_bearing(0, 2), margin));
  EXPECT_TRUE(in_camera_view(camera, pose, at_bearing(32, 2), margin));
  EXPECT_TRUE(in_camera_view(camera, pose, at_bearing(-32, 2), margin));
  EXPECT_FALSE(in_camera_view(camera, pose, at_bearing(33, 2), margin));
  EXPECT_FALSE(in_camera_view(camera, pose, at_bearing(-33, 2), margin));
  EXPECT_TRUE(in_camera_view(camera, pose, at_bearing(42, 2), 0));
  EXPECT_FALSE(in_camera_view(camera, pose, at_bearing(90, 1), 0));
  EXPECT_FALSE(in_camera_view(camera, pose, at_bearing(180, 1), 0));
}

TEST(CameraModel, APointBeyondTheRangeOrOutsideTheVerticalFieldIsNotInView) {
  const CameraModel camera;  // 58 deg high, 5 m
  const Eigen::Isometry3d pose = looking_along_x();
  EXPECT_TRUE(in_camera_view(camera, pose, {4.9, 0, 0}, 0));
  EXPECT_FALSE(in_camera_view(camera, pose, {5.1, 0, 0}, 0));
  const double up = std::tan(28 * M_PI / 180), over = std::tan(30 * M_PI / 180);
  EXPECT_TRUE(in_camera_view(camera, pose, {1, 0, up}, 0));
  EXPECT_FALSE(in_camera_view(camera, pose, {1, 0, over}, 0));
  EXPECT_FALSE(in_camera_view(camera, pose, {1, 0, -over}, 0));
}

TEST(CameraModel, TheViewTurnsAndMovesWithThePose) {
  const CameraModel camera;
  Eigen::Isometry3d pose = looking_along_x();
  pose.prerotate(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));  // now along +y
  pose.pretranslate(Eigen::Vector3d(10, 0, 1));
  EXPECT_TRUE(in_camera_view(camera, pose, {10, 2, 1}, 0));
  EXPECT_FALSE(in_camera_view(camera, pose, {12, 0, 1}, 0));
  EXPECT_FALSE(in_camera_view(camera, pose, {2, 0, 1}, 0));
}
