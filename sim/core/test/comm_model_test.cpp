#include "mpcde/sim/comm_model.hpp"

#include <gtest/gtest.h>

using namespace mpcde::sim;

namespace {

// A camera at the origin looking along +x (optical z = world x).
Eigen::Isometry3d camera_looking_along_x() {
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.translation() = Eigen::Vector3d(0, 0, 1);
  return body * body_to_camera_optical(0.0);
}

CommRule rule(CommModel model, double delay_s = 0.0) {
  CommSpec spec;
  spec.model = model;
  spec.delay_s = delay_s;
  spec.range_m = 5.0;
  return CommRule(spec, 85, 58);
}

const Bounds kBounds{{-10, -10, 0}, {10, 10, 3}};

}  // namespace

TEST(CommRule, DeniedNeverDelivers) {
  const World world(kBounds, {});
  EXPECT_FALSE(rule(CommModel::kDenied).delivery_utime(100, {2, 0, 1}, camera_looking_along_x(), world));
}

TEST(CommRule, IdealDeliversAtOnceAndDelayedLater) {
  const World world(kBounds, {});
  const Eigen::Vector3d behind(-3, 0, 1);
  EXPECT_EQ(*rule(CommModel::kIdeal).delivery_utime(100, behind, camera_looking_along_x(), world), 100);
  EXPECT_EQ(*rule(CommModel::kDelayed, 0.5).delivery_utime(100, behind, camera_looking_along_x(), world),
            500100);
}

TEST(CommRule, FovNeedsFieldOfViewRangeAndLineOfSight) {
  const World open(kBounds, {});
  const auto cam = camera_looking_along_x();
  const CommRule fov = rule(CommModel::kFov, 0.5);
  EXPECT_EQ(*fov.delivery_utime(0, {3, 0, 1}, cam, open), 500000);           // ahead
  EXPECT_EQ(*fov.delivery_utime(0, {3, 2.5, 1}, cam, open), 500000);         // 39.8 deg < 42.5
  EXPECT_FALSE(fov.delivery_utime(0, {3, 3.0, 1}, cam, open));               // 45 deg > 42.5
  EXPECT_FALSE(fov.delivery_utime(0, {-3, 0, 1}, cam, open));                // behind
  EXPECT_FALSE(fov.delivery_utime(0, {5.5, 0, 1}, cam, open));               // beyond range
  EXPECT_FALSE(fov.delivery_utime(0, {3, 0, 1 + 3 * 0.6}, cam, open));       // above 29 deg
  const World pillar(kBounds, {make_cylinder({1.5, 0}, 0.3, 0, 3)});
  EXPECT_FALSE(fov.delivery_utime(0, {3, 0, 1}, cam, pillar)) << "no line of sight";
}
