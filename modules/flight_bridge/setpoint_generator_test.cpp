#include "mpcde/flight_bridge/setpoint_generator.hpp"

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

int flight_setpoint_t_mode(const Command& sp) { return mpcde::setpoint::to_message(sp, 0).mode; }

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

TEST(SetpointGenerator, ExpiredTrajectoryBrakesFromTheMeasuredStateToAHover) {
  auto g = with_odometry(3000000);
  g.set_trajectory(cruise());  // ends at x = 2 m moving at 1 m/s, at utime 3 s
  // The drone lags the plan: at 2.1 s past the end it is at 1.9 m doing 0.8 m/s.
  g.set_odometry(3100000, {1.9, 0, 1.2}, {0.8, 0, 0}, 0.0);
  g.set_planner_alive(3100000);
  auto sp = g.update(3100000);
  EXPECT_EQ(sp->mode, Mode::kBrake);
  EXPECT_EQ(sp->reason, "trajectory expired");
  EXPECT_NEAR(sp->position.x(), 1.9, 1e-9) << "braking starts where the drone is";
  EXPECT_NEAR(sp->velocity.x(), 0.8, 1e-9) << "... at the speed it has";
  g.set_odometry(3300000, {2.05, 0, 1.2}, {0.5, 0, 0}, 0.0);
  sp = g.update(3300000);
  EXPECT_NEAR(sp->velocity.x(), 0.8 - 2.0 * 0.2, 1e-9) << "one brake, from its start";
  g.set_odometry(4000000, {2.06, 0, 1.2}, {0, 0, 0}, 0.0);
  g.set_planner_alive(4000000);
  sp = g.update(4000000);
  EXPECT_EQ(sp->mode, Mode::kHover);
  EXPECT_NEAR(sp->position.x(), 1.9 + 0.8 * 0.8 / 4.0, 1e-9) << "stops v^2 / 2a beyond";
  EXPECT_TRUE(sp->velocity.isZero());
  // The planner lives (its status comes): the drone hovers however long, it does not land.
  for (int64_t t = 4000000; t <= 20000000; t += 500000) {
    g.set_odometry(t, {2.06, 0, 1.2}, {0, 0, 0}, 0.0);
    g.set_planner_alive(t);
    EXPECT_EQ(g.update(t)->mode, Mode::kHover) << t;
  }
}

TEST(SetpointGenerator, APlannerSilentBrakesThenLandsAndAPlanTakesOverAgain) {
  auto g = with_odometry(1000000);
  g.set_trajectory(cruise());  // flies until 3 s: the planner's last sign of life is at 1 s
  const GeneratorParams p;
  const int64_t silent = 1000000 + int64_t(p.planner_timeout_s * 1e6);
  g.set_odometry(silent, {1.5, 0, 1.2}, {1.0, 0, 0}, 0.0);
  EXPECT_EQ(g.update(silent)->mode, Mode::kTrack) << "within the timeout the plan is flown";
  const int64_t t0 = silent + 10000;
  g.set_odometry(t0, {1.51, 0, 1.2}, {1.0, 0, 0}, 0.0);
  auto sp = g.update(t0);
  EXPECT_EQ(sp->mode, Mode::kBrake) << "the trajectory is still valid, but its planner is silent";
  EXPECT_EQ(sp->reason, "planner silent");
  EXPECT_NEAR(sp->position.x(), 1.51, 1e-9);
  // Hovering where it stopped until land_after_s, then down at land_speed_mps to land_height_m.
  const double stop_x = 1.51 + 1.0 / (2 * p.brake_decel_mps2);
  auto at = [&](double s) {
    const int64_t t = t0 + int64_t(s * 1e6);
    g.set_odometry(t, {stop_x, 0, 1.2}, {0, 0, 0}, 0.0);
    return *g.update(t);
  };
  Command flown = at(p.land_after_s - 0.01);
  EXPECT_EQ(flown.mode, Mode::kHover);
  EXPECT_NEAR(flown.position.x(), stop_x, 1e-9);
  flown = at(p.land_after_s + 1.0);
  EXPECT_EQ(flown.mode, Mode::kLand);
  EXPECT_EQ(flown.reason, "planner silent; landing");
  EXPECT_NEAR(flown.position.x(), stop_x, 1e-9);
  EXPECT_NEAR(flown.position.z(), 1.2 - p.land_speed_mps * 1.0, 1e-9);
  EXPECT_NEAR(flown.velocity.z(), -p.land_speed_mps, 1e-12);
  flown = at(p.land_after_s + 60);
  EXPECT_EQ(flown.mode, Mode::kLand);
  EXPECT_EQ(flown.reason, "planner silent; landed");
  EXPECT_NEAR(flown.position.z(), p.land_height_m, 1e-12);
  EXPECT_EQ(flight_setpoint_t_mode(flown), mpcde::flight_setpoint_t::MODE_LAND);
  // A new plan: tracked at once, and a later silence starts the count again.
  PolynomialTrajectory::Coefficients c = PolynomialTrajectory::Coefficients::Zero();
  c(0, 0) = stop_x;
  c(2, 0) = 0.2;
  const int64_t back = t0 + int64_t((p.land_after_s + 61) * 1e6);
  g.set_trajectory(PolynomialTrajectory(back, {10.0}, {c}));
  g.set_odometry(back, {stop_x, 0, 0.2}, {0, 0, 0}, 0.0);
  EXPECT_EQ(g.update(back)->mode, Mode::kTrack);
  const int64_t silent_again = back + int64_t((p.planner_timeout_s + 0.5) * 1e6);
  g.set_odometry(silent_again, {stop_x, 0, 0.2}, {0, 0, 0}, 0.0);
  EXPECT_EQ(g.update(silent_again)->mode, Mode::kHover);
}

TEST(SetpointGenerator, StaleOdometryHoldsTheLastPositionThenLands) {
  auto g = with_odometry(1000000);
  g.set_trajectory(cruise());
  auto sp = g.update(1500000);
  EXPECT_EQ(sp->mode, Mode::kHover);
  EXPECT_EQ(sp->reason, "odometry stale");
  EXPECT_TRUE(sp->position.isApprox(Eigen::Vector3d(0, 0, 1.2)));
  const GeneratorParams p;
  g.set_planner_alive(1500000 + int64_t(p.land_after_s * 1e6));
  sp = g.update(1500000 + int64_t((p.land_after_s + 0.5) * 1e6));
  EXPECT_EQ(sp->mode, Mode::kLand) << "without odometry the drone does not stay up for good";
  EXPECT_EQ(sp->reason, "odometry stale; landing");
  EXPECT_TRUE(sp->position.isApprox(Eigen::Vector3d(0, 0, 1.2 - 0.5 * p.land_speed_mps)));
}
