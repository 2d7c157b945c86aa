// Open-loop behaviour of the Quadrotor model: translation against the analytic solution, and the
// attitude lag and limits, at every step size the simulator may use.
#include "mpcde/sim/quadrotor.hpp"

#include "mpcde/sim/attitude.hpp"
#include "mpcde/sim/controller.hpp"
#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <ostream>
#include <string>

namespace mpcde::sim {
namespace {

using test::kPi;
using test::steps_in;

// Angle between the thrust axes of A and B.
double tilt_between(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Vector3d za = a * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zb = b * Eigen::Vector3d::UnitZ();
  return std::atan2(za.cross(zb).norm(), za.dot(zb));
}

// Level attitude at YAW tilted by TILT toward heading 0 (nose down).
Eigen::Quaterniond tilted(double tilt, double yaw = 0) {
  return attitude_from(Eigen::Vector3d(std::sin(tilt), 0, std::cos(tilt)), yaw);
}

class Model : public ::testing::TestWithParam<double> {
 protected:
  double dt() const { return GetParam(); }
  QuadrotorParams params_;
};

TEST_P(Model, FreeFallMatchesTheAnalyticSolutionWithDrag) {
  params_.min_thrust_to_weight = 0;
  Quadrotor quad(params_, Quadrotor::hovering_at({1, 2, 100}, 0.3, params_));
  const AttitudeCommand cut{0, quad.state().attitude, 0};
  const double duration = 3.0;
  for (int i = 0; i < steps_in(duration, dt()); ++i) quad.step(dt(), cut);

  // v' = -g - k v from rest: v = -(g/k)(1 - e^{-kt}), z = z0 - (g/k)(t - (1 - e^{-kt})/k).
  const double g = params_.gravity;
  const double k = params_.linear_drag_per_s;
  const double t = duration;
  EXPECT_NEAR(quad.state().velocity.z(), -(g / k) * (1 - std::exp(-k * t)), 1e-9);
  EXPECT_NEAR(quad.state().position.z(), 100 - (g / k) * (t - (1 - std::exp(-k * t)) / k), 1e-9);
  EXPECT_LT(quad.state().velocity.z(), -g * t * 0.9);  // drag takes a few percent, no more
  EXPECT_NEAR(quad.state().position.x(), 1, 1e-12);
  EXPECT_NEAR(quad.state().position.y(), 2, 1e-12);
  EXPECT_EQ(quad.state().thrust_accel, 0);
}

TEST_P(Model, AFallStopsOnTheGroundItStandsOn) {
  params_.min_thrust_to_weight = 0;
  Quadrotor quad(params_, Quadrotor::hovering_at({1, 2, 1.0}, 0.3, params_));
  const AttitudeCommand cut{0, quad.state().attitude, 0};
  for (int i = 0; i < steps_in(2.0, dt()); ++i) {
    quad.step(dt(), cut);
    quad.stand_on(0.25);
    EXPECT_GE(quad.state().position.z(), 0.25);
  }
  EXPECT_DOUBLE_EQ(quad.state().position.z(), 0.25);  // fallen 0.75 m in 0.4 s, then resting
  EXPECT_LE(quad.state().velocity.z(), 0.0);
  EXPECT_GE(quad.state().velocity.z(), -params_.gravity * dt() * 1.01);  // what one step adds, no more
  EXPECT_NEAR(quad.state().position.x(), 1, 1e-12);
}

TEST_P(Model, ZeroThrustCommandIsClampedToTheMinimum) {
  Quadrotor quad(params_, Quadrotor::hovering_at({0, 0, 100}, 0, params_));
  const double duration = 1.0;
  for (int i = 0; i < steps_in(duration, dt()); ++i) quad.step(dt(), {0, quad.state().attitude, 0});

  const double g = params_.gravity;
  const double k = params_.linear_drag_per_s;
  const double a = -(1 - params_.min_thrust_to_weight) * g;  // net of the minimum thrust
  EXPECT_DOUBLE_EQ(quad.state().thrust_accel, params_.min_thrust_to_weight * g);
  EXPECT_NEAR(quad.state().velocity.z(), (a / k) * (1 - std::exp(-k * duration)), 1e-9);
}

TEST_P(Model, AbsurdCommandIsClampedToEveryLimit) {
  Quadrotor quad(params_, Quadrotor::hovering_at({0, 0, 0}, 0, params_));
  // Far more thrust than the motors give, rolled 2.5 rad, spinning at 1000 rad/s.
  const AttitudeCommand absurd{1e9, Eigen::Quaterniond(Eigen::AngleAxisd(2.5, Eigen::Vector3d::UnitX())),
                               1e3};
  for (int i = 0; i < steps_in(1.0, dt()); ++i) {
    const QuadrotorState before = quad.state();
    quad.step(dt(), absurd);
    const QuadrotorState& s = quad.state();
    ASSERT_DOUBLE_EQ(s.thrust_accel, params_.max_thrust_to_weight * params_.gravity);
    ASSERT_LE(tilt_of(s.attitude), params_.max_tilt_rad + 1e-9);
    ASSERT_LE(tilt_between(before.attitude, s.attitude), params_.max_tilt_rate_rad_s * dt() + 1e-12);
    ASSERT_NEAR(wrap_angle(yaw_of(s.attitude) - yaw_of(before.attitude)),
                params_.max_yaw_rate_rad_s * dt(), 1e-9);
  }
  EXPECT_NEAR(tilt_of(quad.state().attitude), params_.max_tilt_rad, 1e-6);

  quad.step(dt(), {-1e9, absurd.attitude, -1e3});
  EXPECT_DOUBLE_EQ(quad.state().thrust_accel, params_.min_thrust_to_weight * params_.gravity);
}

TEST_P(Model, StraightDownCommandLevelsOut) {
  Quadrotor quad(params_, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), tilted(0.4),
                           Eigen::Vector3d::Zero(), params_.gravity});
  const AttitudeCommand down{params_.gravity,
                             Eigen::Quaterniond(Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitY())), 0};
  for (int i = 0; i < steps_in(1.0, dt()); ++i) quad.step(dt(), down);
  EXPECT_LT(tilt_of(quad.state().attitude), 1e-6);
}

TEST_P(Model, AttitudeFollowsItsCommandWithTheFirstOrderLag) {
  // Steps small enough that no rate limit acts: after one time constant 1/e of each is left.
  Quadrotor quad(params_, Quadrotor::hovering_at({0, 0, 0}, 0, params_));
  const AttitudeCommand cmd{params_.gravity, tilted(0.1, 0.05), 0};
  for (int i = 0; i < steps_in(params_.attitude_time_constant_s, dt()); ++i) quad.step(dt(), cmd);
  EXPECT_NEAR(tilt_of(quad.state().attitude), 0.1 * (1 - std::exp(-1.0)), 1e-9);
  EXPECT_NEAR(yaw_of(quad.state().attitude), 0.05 * (1 - std::exp(-1.0)), 1e-9);
}

TEST_P(Model, TiltMotionIsRateLimited) {
  Quadrotor quad(params_, Quadrotor::hovering_at({0, 0, 0}, 0, params_));
  const AttitudeCommand cmd{params_.gravity, tilted(0.6), 0};
  const double max_step = params_.max_tilt_rate_rad_s * dt();
  // The lag alone would start at 0.6 / tau = 12 rad/s.
  quad.step(dt(), cmd);
  EXPECT_NEAR(tilt_of(quad.state().attitude), max_step, 1e-12);
  EXPECT_NEAR(quad.state().angular_velocity_body.norm(), params_.max_tilt_rate_rad_s, 1e-9);
  for (int i = 1; i < steps_in(1.0, dt()); ++i) {
    const Eigen::Quaterniond before = quad.state().attitude;
    quad.step(dt(), cmd);
    ASSERT_LE(tilt_between(before, quad.state().attitude), max_step + 1e-12);
    ASSERT_LE(quad.state().angular_velocity_body.norm(), params_.max_tilt_rate_rad_s + 1e-9);
  }
  EXPECT_NEAR(tilt_of(quad.state().attitude), 0.6, 1e-6);
}

TEST_P(Model, YawRateFeedForwardRemovesTheLag) {
  // A heading moving at 1 rad/s: with the rate fed forward the model keeps up exactly, without
  // it the lag leaves rate x tau behind.
  const double rate = 1.0;
  for (const double feed_forward : {rate, 0.0}) {
    Quadrotor quad(params_, Quadrotor::hovering_at({0, 0, 0}, 0, params_));
    double t = 0;
    for (int i = 0; i < steps_in(2.0, dt()); ++i) {
      quad.step(dt(), {params_.gravity, tilted(0, rate * t), feed_forward});
      t += dt();
    }
    // The lag's steady ramp error, rate x tau in continuous time, for a command held over dt.
    const double lag_error = rate * dt() / -std::expm1(-dt() / params_.attitude_time_constant_s);
    const double behind = wrap_angle(rate * t - yaw_of(quad.state().attitude));
    EXPECT_NEAR(behind, feed_forward == 0 ? lag_error : 0, 1e-9);
    EXPECT_LT((quad.state().angular_velocity_body - Eigen::Vector3d(0, 0, rate)).norm(), 1e-6);
  }
}

TEST_P(Model, InvertedStartRecoversToTheCommand) {
  Quadrotor quad(params_, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                           Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX())),
                           Eigen::Vector3d::Zero(), params_.gravity});
  for (int i = 0; i < steps_in(1.5, dt()); ++i) quad.step(dt(), {params_.gravity, tilted(0, 1.0), 0});
  const QuadrotorState& s = quad.state();
  EXPECT_TRUE(s.position.allFinite() && s.velocity.allFinite() && s.angular_velocity_body.allFinite());
  EXPECT_LT(tilt_of(s.attitude), 1e-6);
  EXPECT_NEAR(yaw_of(s.attitude), 1.0, 1e-6);
}

TEST_P(Model, ZeroAttitudeQuaternionHoldsTheAttitude) {
  Quadrotor quad(params_, {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), tilted(0.3, -1.0),
                           Eigen::Vector3d::Zero(), params_.gravity});
  quad.step(dt(), {params_.gravity, Eigen::Quaterniond(0, 0, 0, 0), 0});
  EXPECT_NEAR(tilt_of(quad.state().attitude), 0.3, 1e-12);
  EXPECT_NEAR(yaw_of(quad.state().attitude), -1.0, 1e-12);
  EXPECT_LT(quad.state().angular_velocity_body.norm(), 1e-9);
}

TEST_P(Model, HoverIsAnEquilibrium) {
  Quadrotor quad(params_, Quadrotor::hovering_at({3, -4, 5}, 2.0, params_));
  const AttitudeCommand hover{params_.gravity, quad.state().attitude, 0};
  for (int i = 0; i < steps_in(10.0, dt()); ++i) quad.step(dt(), hover);
  EXPECT_LT((quad.state().position - Eigen::Vector3d(3, -4, 5)).norm(), 1e-9);
  EXPECT_NEAR(yaw_of(quad.state().attitude), 2.0, 1e-12);
}

TEST_P(Model, RejectsANonPositiveStepAndAZeroInitialAttitude) {
  QuadrotorState zero = Quadrotor::hovering_at({0, 0, 0}, 0, params_);
  zero.attitude = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_THROW(Quadrotor(params_, zero), std::invalid_argument);

  Quadrotor quad(params_, Quadrotor::hovering_at({0, 0, 0}, 0, params_));
  EXPECT_THROW(quad.step(0, {}), std::invalid_argument);
  EXPECT_THROW(quad.step(-dt(), {}), std::invalid_argument);
  EXPECT_THROW(quad.step(std::nan(""), {}), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(sim_dynamics, Model, test::kSteps, test::step_name);

struct BadParams {
  const char* name;
  std::function<void(QuadrotorParams&)> spoil;
};

void PrintTo(const BadParams& c, std::ostream* os) { *os << c.name; }

class InvalidParams : public ::testing::TestWithParam<BadParams> {};

TEST_P(InvalidParams, AreRejected) {
  QuadrotorParams p;
  GetParam().spoil(p);
  EXPECT_THROW(validate(p), std::invalid_argument);
  EXPECT_THROW(Quadrotor(p, Quadrotor::hovering_at({0, 0, 0}, 0, p)), std::invalid_argument);
  EXPECT_THROW(TrackingController({}, p), std::invalid_argument);
}

INSTANTIATE_TEST_SUITE_P(
    sim_dynamics, InvalidParams,
    ::testing::Values(BadParams{"mass", [](QuadrotorParams& p) { p.mass_kg = 0; }},
                      BadParams{"gravity", [](QuadrotorParams& p) { p.gravity = -9.81; }},
                      BadParams{"min_thrust", [](QuadrotorParams& p) { p.min_thrust_to_weight = -0.1; }},
                      BadParams{"thrust_range", [](QuadrotorParams& p) { p.max_thrust_to_weight = 0.05; }},
                      BadParams{"tilt_right_angle", [](QuadrotorParams& p) { p.max_tilt_rad = kPi / 2; }},
                      BadParams{"tilt_nan", [](QuadrotorParams& p) { p.max_tilt_rad = std::nan(""); }},
                      BadParams{"time_constant", [](QuadrotorParams& p) { p.attitude_time_constant_s = -1; }},
                      BadParams{"tilt_rate", [](QuadrotorParams& p) { p.max_tilt_rate_rad_s = 0; }},
                      BadParams{"yaw_rate", [](QuadrotorParams& p) { p.max_yaw_rate_rad_s = -2; }},
                      BadParams{"drag", [](QuadrotorParams& p) { p.linear_drag_per_s = -0.05; }}),
    [](const ::testing::TestParamInfo<BadParams>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace mpcde::sim
