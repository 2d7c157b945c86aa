#include "setpoint_generator.hpp"

#include <gtest/gtest.h>

using namespace mpcde::flight_bridge;
using mpcde::trajectory::PolynomialTrajectory;

namespace {

// 1 m/s along x for 2 s, starting at x = 0, from utime 1 s.
PolynomialTrajectory cruise() {
  PolynomialTrajectory::Coefficients c = PolynomialTrajectory::Coefficients::Zero();
  c(0, 1) = 1.0;
  c(2, 0) = 1.2;
  return PolynomialTrajectory(1000000, {2.0}, {c});
}

SetpointGenerator with_odometry(int64_t utime) {
  SetpointGenerator g{GeneratorParams{}};
  g.set_odometry(utime, {0, 0, 1.2}, {0, 0, 0}, 0.3);
  return g;
}

}  // namespace

TEST(SetpointGenerator, NothingBeforeOdometryThenHoverWithoutTrajectory) {
  SetpointGenerator g{GeneratorParams{}};
  EXPECT_FALSE(g.update(0));
  g.set_odometry(0, {1, 2, 1.2}, {0, 0, 0}, 0.3);
  const auto sp = g.update(10000);
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->mode, Mode::kHover);
  EXPECT_EQ(sp->reason, "no trajectory");
  EXPECT_TRUE(sp->position.isApprox(Eigen::Vector3d(1, 2, 1.2)));
  EXPECT_DOUBLE_EQ(sp->yaw, 0.3);
}

TEST(SetpointGenerator, TracksTheTrajectoryWithItsHeading) {
  auto g = with_odometry(1500000);
  g.set_trajectory(cruise());
  const auto sp = g.update(1500000);
  EXPECT_EQ(sp->mode, Mode::kTrack);
  EXPECT_NEAR(sp->position.x(), 0.5, 1e-12);
  EXPECT_NEAR(sp->velocity.x(), 1.0, 1e-12);
  EXPECT_NEAR(sp->yaw, 0.0, 1e-12);
}

TEST(SetpointGenerator, FollowsTheYawPlanAcrossPlusMinusPi) {
  auto g = with_odometry(1000000);
  g.set_trajectory(cruise());
  // From 3.1 rad through pi to -3.1 rad in one 0.1 s step.
  g.set_yaw_plan({1000000, 0.1, {3.1, -3.1, -3.0}, {0.83, 0.83, 0.0}});
  const auto sp = g.update(1050000);
  EXPECT_NEAR(std::abs(sp->yaw), M_PI, 1e-9) << "halfway is pi, not 0";
  EXPECT_NEAR(sp->yaw_rate, 0.83, 1e-12);
  // Past the plan's horizon plus timeout, the heading takes over again.
  g.set_odometry(1900000, {0.9, 0, 1.2}, {1, 0, 0}, 0.0);
  EXPECT_NEAR(g.update(1900000)->yaw, 0.0, 1e-12);
}

TEST(SetpointGenerator, ExpiredTrajectoryBrakesToAHoverAhead) {
  auto g = with_odometry(3000000);
  g.set_trajectory(cruise());  // ends at x = 2 m moving at 1 m/s, at utime 3 s
  g.set_odometry(3100000, {2.1, 0, 1.2}, {1, 0, 0}, 0.0);
  auto sp = g.update(3100000);
  EXPECT_EQ(sp->mode, Mode::kBrake);
  EXPECT_EQ(sp->reason, "trajectory expired");
  EXPECT_NEAR(sp->velocity.x(), 1.0, 1e-9) << "braking starts from the trajectory's end state";
  g.set_odometry(3300000, {2.2, 0, 1.2}, {0.6, 0, 0}, 0.0);
  sp = g.update(3300000);
  EXPECT_NEAR(sp->velocity.x(), 1.0 - 2.0 * 0.2, 1e-9);
  g.set_odometry(4000000, {2.25, 0, 1.2}, {0, 0, 0}, 0.0);
  sp = g.update(4000000);
  EXPECT_EQ(sp->mode, Mode::kHover);
  EXPECT_NEAR(sp->position.x(), 2.0 + 1.0 * 0.5 / 2, 1e-9) << "stops v^2 / 2a beyond the end";
  EXPECT_TRUE(sp->velocity.isZero());
}

TEST(SetpointGenerator, StaleOdometryHoldsTheLastPosition) {
  auto g = with_odometry(1000000);
  g.set_trajectory(cruise());
  const auto sp = g.update(1500000);
  EXPECT_EQ(sp->mode, Mode::kHover);
  EXPECT_EQ(sp->reason, "odometry stale");
  EXPECT_TRUE(sp->position.isApprox(Eigen::Vector3d(0, 0, 1.2)));
}

TEST(WrapAngle, IntoMinusPiPi) {
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-12);
}
