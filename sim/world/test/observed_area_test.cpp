#include "mpcde/sim/observed_area.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mpcde::sim {
namespace {

using Eigen::Vector3d;

const Bounds kBounds{{-5, -5, 0}, {5, 5, 3}};

Eigen::Isometry3d camera_at(const Vector3d& p, double yaw) {
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  body.translation() = p;
  return body * body_to_camera_optical(0);
}

Intrinsics fov90() { return Intrinsics{100, 80, 50, 50, 50, 40}; }  // fx = width / 2: 90 deg

TEST(ObservedArea, QuarterDiscWithoutObstacles) {
  const World world(kBounds, {});
  ObservedArea s(kBounds);
  s.observe(world, camera_at({0, 0, 1}, 0), fov90(), 2.0);
  EXPECT_NEAR(s.area_m2(), M_PI, 0.03 * M_PI);  // pi 2^2 / 4
  EXPECT_NEAR(s.area_m2(), s.cells_marked() * 0.01, 1e-12);
  // The union: the same view again adds nothing, the opposite view as much again.
  const int once = s.cells_marked();
  s.observe(world, camera_at({0, 0, 1}, 0), fov90(), 2.0);
  EXPECT_EQ(s.cells_marked(), once);
  s.observe(world, camera_at({0, 0, 1}, M_PI), fov90(), 2.0);
  EXPECT_NEAR(s.area_m2(), 2 * M_PI, 0.03 * 2 * M_PI);
}

// Pillar of radius 0.2 at 1 m on the axis: it hides, within asin(0.2) of the axis, everything
// past its near surface t(phi) = cos phi - sqrt(r^2 - sin^2 phi).
TEST(ObservedArea, PillarCastsShadow) {
  const double r = 0.2, R = 2.0;
  const World world(kBounds, {make_cylinder({1, 0}, r, 0, 3)});
  ObservedArea s(kBounds);
  s.observe(world, camera_at({0, 0, 1}, 0), fov90(), R);
  const double alpha = std::asin(r);
  double shadow = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double phi = -alpha + (k + 0.5) * 2 * alpha / n;
    const double t = std::cos(phi) - std::sqrt(r * r - std::sin(phi) * std::sin(phi));
    shadow += 0.5 * (R * R - t * t) * 2 * alpha / n;
  }
  EXPECT_NEAR(s.area_m2(), M_PI - shadow, 0.03 * M_PI);
  ObservedArea open(kBounds);
  open.observe(World(kBounds, {}), camera_at({0, 0, 1}, 0), fov90(), R);
  EXPECT_NEAR(open.area_m2() - s.area_m2(), shadow, 0.12 * shadow);
}

// A box below the camera blocks no line of sight but its own footprint is not floor.
TEST(ObservedArea, ShortPrismOnlyRemovesItsFootprint) {
  const World world(kBounds, {make_box({1, 0}, {0.4, 0.4}, 0, 0, 0.5)});
  ObservedArea s(kBounds), open(kBounds);
  s.observe(world, camera_at({0, 0, 1}, 0), fov90(), 2.0);
  open.observe(World(kBounds, {}), camera_at({0, 0, 1}, 0), fov90(), 2.0);
  EXPECT_EQ(open.cells_marked() - s.cells_marked(), 16);  // 0.4 m square: 4 x 4 cells
}

TEST(ObservedArea, NoHeadingMarksNothing) {
  const World world(kBounds, {});
  ObservedArea s(kBounds);
  Eigen::Isometry3d down = Eigen::Isometry3d::Identity();  // optical z along -z_W
  down.linear() = Eigen::AngleAxisd(M_PI, Vector3d::UnitX()).toRotationMatrix();
  down.translation() = Vector3d(0, 0, 1);
  s.observe(world, down, fov90(), 2.0);
  EXPECT_EQ(s.cells_marked(), 0);
  EXPECT_THROW(ObservedArea(kBounds, 0), std::invalid_argument);
}

}  // namespace
}  // namespace mpcde::sim
