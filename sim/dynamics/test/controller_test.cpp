// The TrackingController flying the Quadrotor model in closed loop, and its output for
// degenerate inputs.
#include "mpcde/sim/controller.hpp"

#include "mpcde/sim/attitude.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <ostream>
#include <string>

namespace mpcde::sim {
namespace {

using test::kPi;
using test::steps_in;

bool finite(const QuadrotorState& s) {
  return s.position.allFinite() && s.velocity.allFinite() && s.attitude.coeffs().allFinite() &&
         s.angular_velocity_body.allFinite() && std::isfinite(s.thrust_accel);
}

bool finite(const AttitudeCommand& c) {
  return std::isfinite(c.thrust_accel) && c.attitude.coeffs().allFinite() &&
         std::isfinite(c.yaw_rate);
}

// The controller flying the model at step DT; records the extremes the limits bound.
class Flight {
 public:
  Flight(double dt, const QuadrotorState& start, QuadrotorParams params = {})
      : dt_(dt), quad_(params, start), controller_({}, params) {}

  // Flies for DURATION s tracking SETPOINT(t); EACH(t, state) after every step.
  void fly(double duration, const std::function<Setpoint(double)>& setpoint,
           const std::function<void(double, const QuadrotorState&)>& each = {}) {
    const QuadrotorParams& p = quad_.params();
    for (int i = 0; i < steps_in(duration, dt_); ++i) {
      const AttitudeCommand cmd = controller_.compute(quad_.state(), setpoint(t_));
      ASSERT_TRUE(finite(cmd));
      max_command_tilt = std::max(max_command_tilt, tilt_of(cmd.attitude));
      ASSERT_GE(cmd.thrust_accel, p.min_thrust_to_weight * p.gravity);
      ASSERT_LE(cmd.thrust_accel, p.max_thrust_to_weight * p.gravity);

      const double yaw_before = yaw_of(quad_.state().attitude);
      quad_.step(dt_, cmd);
      t_ += dt_;
      const QuadrotorState& s = quad_.state();
      ASSERT_TRUE(finite(s));
      max_tilt = std::max(max_tilt, tilt_of(s.attitude));
      max_yaw_rate = std::max(max_yaw_rate, std::abs(wrap_angle(yaw_of(s.attitude) - yaw_before)) / dt_);
      max_speed = std::max(max_speed, s.velocity.norm());
      if (each) each(t_, s);
    }
  }

  // The limits of the model's parameters held throughout.
  void expect_within_limits() const {
    const QuadrotorParams& p = quad_.params();
    EXPECT_LE(max_tilt, p.max_tilt_rad + 1e-9);
    EXPECT_LE(max_command_tilt, p.max_tilt_rad + 1e-9);
    EXPECT_LE(max_yaw_rate, p.max_yaw_rate_rad_s + 1e-9);
  }

  const QuadrotorState& state() const { return quad_.state(); }
  const QuadrotorParams& params() const { return quad_.params(); }

  double max_tilt = 0;
  double max_command_tilt = 0;
  double max_yaw_rate = 0;
  double max_speed = 0;

 private:
  double dt_;
  double t_ = 0;
  Quadrotor quad_;
  TrackingController controller_;
};

Setpoint hold(const Eigen::Vector3d& position, double yaw = 0) {
  Setpoint sp;
  sp.position = position;
  sp.yaw = yaw;
  return sp;
}

class ClosedLoop : public ::testing::TestWithParam<double> {
 protected:
  double dt() const { return GetParam(); }
  const QuadrotorParams params_{};
};

TEST_P(ClosedLoop, HoverHolds) {
  const Eigen::Vector3d start(1, 2, 3);
  Flight f(dt(), Quadrotor::hovering_at(start, 0.5, params_));
  f.fly(10.0, [&](double) { return hold(start, 0.5); });
  EXPECT_LT((f.state().position - start).norm(), 0.01);
  EXPECT_LT(f.state().velocity.norm(), 1e-3);
  EXPECT_NEAR(yaw_of(f.state().attitude), 0.5, 1e-9);
}

// A 1 m step from hover at the origin along DIRECTION: overshoot, settling and the limits.
void expect_clean_step(double dt, const Eigen::Vector3d& direction) {
  Flight f(dt, Quadrotor::hovering_at({0, 0, 0}, 0, {}));
  double overshoot = 0;
  double settled_at = 0;  // the last time the error was outside 5 cm
  f.fly(6.0, [&](double) { return hold(direction); },
        [&](double t, const QuadrotorState& s) {
          overshoot = std::max(overshoot, s.position.dot(direction) - 1.0);
          if ((s.position - direction).norm() > 0.05) settled_at = t;
        });
  EXPECT_LT(overshoot, 0.10);
  EXPECT_LT(settled_at, 4.0);
  EXPECT_LT((f.state().position - direction).norm(), 0.01);
  f.expect_within_limits();
}

TEST_P(ClosedLoop, StepInXSettlesWithoutOvershoot) { expect_clean_step(dt(), Eigen::Vector3d::UnitX()); }

TEST_P(ClosedLoop, StepInZSettlesWithoutOvershoot) {
  expect_clean_step(dt(), Eigen::Vector3d::UnitZ());
  expect_clean_step(dt(), -Eigen::Vector3d::UnitZ());
}

TEST_P(ClosedLoop, YawStepIsRateLimitedAndReachesTheTarget) {
  Flight f(dt(), Quadrotor::hovering_at({0, 0, 0}, 0, params_));
  double drift = 0;
  f.fly(3.0, [](double) { return hold({0, 0, 0}, 3.0); },
        [&](double, const QuadrotorState& s) { drift = std::max(drift, s.position.norm()); });
  EXPECT_NEAR(f.max_yaw_rate, params_.max_yaw_rate_rad_s, 1e-9);  // the limit acted
  EXPECT_NEAR(yaw_of(f.state().attitude), 3.0, 1e-3);
  EXPECT_LT(drift, 0.01);
  f.expect_within_limits();
}

TEST_P(ClosedLoop, YawTurnsTheShortWayAcrossPi) {
  Flight f(dt(), Quadrotor::hovering_at({0, 0, 0}, 3.0, params_));
  double turned = 0;  // unwrapped rotation
  double previous = 3.0;
  double closest_to_zero = kPi;
  f.fly(2.0, [](double) { return hold({0, 0, 0}, -3.0); },
        [&](double, const QuadrotorState& s) {
          const double yaw = yaw_of(s.attitude);
          turned += wrap_angle(yaw - previous);
          previous = yaw;
          closest_to_zero = std::min(closest_to_zero, std::abs(yaw));
        });
  EXPECT_NEAR(turned, 2 * kPi - 6.0, 1e-3);  // +0.283 rad through pi, not -6 rad through 0
  EXPECT_GT(closest_to_zero, 2.99);
  EXPECT_NEAR(wrap_angle(yaw_of(f.state().attitude) + 3.0), 0, 1e-3);
  f.expect_within_limits();
}

// Largest position and yaw errors after the start from rest on a circle of radius 2 m at 1 m/s,
// heading along the track, with every feed-forward term (the jerk only if WITH_JERK).
struct CircleErrors {
  double position = 0;
  double yaw = 0;
};

CircleErrors fly_circle(double dt, bool with_jerk) {
  const double r = 2.0;
  const double w = 0.5;
  const Eigen::Vector3d center(0, 0, 2);
  auto circle = [&](double t) {
    const double c = std::cos(w * t);
    const double s = std::sin(w * t);
    Setpoint sp;
    sp.position = center + r * Eigen::Vector3d(c, s, 0);
    sp.velocity = r * w * Eigen::Vector3d(-s, c, 0);
    sp.acceleration = -r * w * w * Eigen::Vector3d(c, s, 0);
    if (with_jerk) sp.jerk = r * w * w * w * Eigen::Vector3d(s, -c, 0);
    sp.yaw = wrap_angle(w * t + kPi / 2);
    sp.yaw_rate = w;
    return sp;
  };
  Flight f(dt, Quadrotor::hovering_at(circle(0).position, circle(0).yaw, {}));
  CircleErrors e;
  f.fly(16.0, circle, [&](double t, const QuadrotorState& s) {
    if (t < 4.0) return;  // the start from rest
    const Setpoint sp = circle(t);
    e.position = std::max(e.position, (s.position - sp.position).norm());
    e.yaw = std::max(e.yaw, std::abs(wrap_angle(yaw_of(s.attitude) - sp.yaw)));
  });
  f.expect_within_limits();
  return e;
}

TEST_P(ClosedLoop, TracksACircleWithFeedForward) {
  const CircleErrors e = fly_circle(dt(), true);
  EXPECT_LT(e.position, 0.05);
  EXPECT_LT(e.position, 0.001);  // what the feed-forward achieves against this model
  EXPECT_LT(e.yaw, 0.001);
}

TEST_P(ClosedLoop, JerkFeedForwardCompensatesTheAttitudeLag) {
  EXPECT_GT(fly_circle(dt(), false).position, 4 * fly_circle(dt(), true).position);
}

TEST_P(ClosedLoop, LargeErrorIsRecoveredAtBoundedSpeedWithoutOvershoot) {
  // The clamped position error bounds the approach speed near kp / kv x max_position_error.
  Flight f(dt(), Quadrotor::hovering_at({0, 0, 0}, 0, params_));
  const ControllerGains gains;
  double overshoot = 0;
  f.fly(12.0, [](double) { return hold({20, 0, 0}); },
        [&](double, const QuadrotorState& s) { overshoot = std::max(overshoot, s.position.x() - 20); });
  EXPECT_LT(f.max_speed, gains.kp.x() / gains.kv.x() * gains.max_position_error * 1.05);
  EXPECT_LT(overshoot, 0.10);
  EXPECT_LT((f.state().position - Eigen::Vector3d(20, 0, 0)).norm(), 0.05);
  f.expect_within_limits();
}

TEST_P(ClosedLoop, HugeErrorsStayFiniteAndWithinLimits) {
  Flight f(dt(), Quadrotor::hovering_at({0, 0, 0}, 0, params_));
  Setpoint wild;
  wild.position = {1e200, -1e200, 1e12};
  wild.velocity = {-1e12, 1e200, -1e9};
  wild.acceleration = {1e9, 1e9, -1e12};
  wild.jerk = {-1e300, 1e300, 1e300};
  wild.yaw = 1e6;
  f.fly(1.0, [&](double) { return wild; });
  f.expect_within_limits();
}

INSTANTIATE_TEST_SUITE_P(sim_dynamics, ClosedLoop, test::kSteps, test::step_name);

struct DegenerateCase {
  const char* name;
  QuadrotorParams params;
  QuadrotorState state;
  Setpoint setpoint;
};

void PrintTo(const DegenerateCase& c, std::ostream* os) { *os << c.name; }

QuadrotorParams without_minimum_thrust() {
  QuadrotorParams p;
  p.min_thrust_to_weight = 0;
  return p;
}

Setpoint demand(const Eigen::Vector3d& acceleration) {
  Setpoint sp;
  sp.acceleration = acceleration;
  return sp;
}

class DegenerateSetpoint : public ::testing::TestWithParam<DegenerateCase> {};

TEST_P(DegenerateSetpoint, GivesAFiniteCommandWithinTheLimits) {
  const DegenerateCase& c = GetParam();
  const TrackingController controller({}, c.params);
  const AttitudeCommand cmd = controller.compute(c.state, c.setpoint);
  ASSERT_TRUE(finite(cmd));
  EXPECT_NEAR(cmd.attitude.norm(), 1, 1e-12);
  EXPECT_LE(tilt_of(cmd.attitude), c.params.max_tilt_rad + 1e-9);
  EXPECT_GE(cmd.thrust_accel, c.params.min_thrust_to_weight * c.params.gravity);
  EXPECT_LE(cmd.thrust_accel, c.params.max_thrust_to_weight * c.params.gravity);
}

const QuadrotorParams kDefault;
const QuadrotorState kHover = Quadrotor::hovering_at({0, 0, 0}, 0, kDefault);
const QuadrotorState kInverted{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                               Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX())),
                               Eigen::Vector3d::Zero(), 0};

INSTANTIATE_TEST_SUITE_P(
    sim_dynamics, DegenerateSetpoint,
    ::testing::Values(
        // Free fall asked for: a_d is exactly zero, with and without a minimum thrust.
        DegenerateCase{"zero_demand", without_minimum_thrust(), kHover, demand({0, 0, -9.81})},
        DegenerateCase{"zero_demand_min_thrust", kDefault, kHover, demand({0, 0, -9.81})},
        // Huge horizontal demand along the heading: uncapped, z_B,d would be horizontal.
        DegenerateCase{"demand_along_heading", kDefault, kHover, demand({1e9, 0, -9.81})},
        DegenerateCase{"huge_position_error", kDefault, kHover, hold({1e250, -1e250, 1e250})},
        DegenerateCase{"huge_downward_demand", kDefault, kHover, demand({0, 0, -1e12})},
        // Thrust along an inverted body z would be negative.
        DegenerateCase{"inverted_state", kDefault, kInverted, hold({0, 0, 5})}),
    [](const ::testing::TestParamInfo<DegenerateCase>& info) { return std::string(info.param.name); });

struct BadGains {
  const char* name;
  std::function<void(ControllerGains&)> spoil;
};

void PrintTo(const BadGains& c, std::ostream* os) { *os << c.name; }

class InvalidGains : public ::testing::TestWithParam<BadGains> {};

TEST_P(InvalidGains, AreRejected) {
  ControllerGains g;
  GetParam().spoil(g);
  EXPECT_THROW(validate(g), std::invalid_argument);
  EXPECT_THROW(TrackingController(g, {}), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(
    sim_dynamics, InvalidGains,
    ::testing::Values(
        BadGains{"negative_kp", [](ControllerGains& g) { g.kp.y() = -1; }},
        BadGains{"nan_kv", [](ControllerGains& g) { g.kv.z() = std::nan(""); }},
        BadGains{"zero_max_accel", [](ControllerGains& g) { g.max_accel = 0; }},
        BadGains{"zero_max_position_error", [](ControllerGains& g) { g.max_position_error = 0; }}),
    [](const ::testing::TestParamInfo<BadGains>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace mpcde::sim
