#include "mpcde/sim/quadrotor.hpp"

#include "mpcde/sim/attitude.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mpcde::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;

void require(bool ok, const char* field, const char* range) {
  if (!ok) throw std::invalid_argument(std::string("QuadrotorParams.") + field + " must be " + range);
}

// Z (unit) with its tilt limited to MAX_TILT, keeping its direction of tilt.
Eigen::Vector3d limit_tilt(const Eigen::Vector3d& z, double max_tilt) {
  const double horizontal = std::hypot(z.x(), z.y());
  if (std::atan2(horizontal, z.z()) <= max_tilt) return z;
  // Straight down there is no direction of tilt to keep.
  if (horizontal < kEps) return Eigen::Vector3d::UnitZ();
  const double s = std::sin(max_tilt) / horizontal;
  return {z.x() * s, z.y() * s, std::cos(max_tilt)};
}

// Unit axis that turns unit FROM toward unit TO along the great circle.
Eigen::Vector3d great_circle_axis(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  const Eigen::Vector3d axis = from.cross(to);
  const double n = axis.norm();
  // Parallel or opposite: any perpendicular axis is a great circle through both.
  return n > kEps ? Eigen::Vector3d(axis / n) : from.unitOrthogonal();
}

// phi1 = integral_0^dt e^{-k s} ds and phi2 = integral_0^dt phi1(s) ds; the series avoids the
// cancellation of the closed forms as k*dt goes to 0 (k = 0 is valid: no drag).
void drag_integrals(double k, double dt, double& phi1, double& phi2) {
  const double x = k * dt;
  if (x < 1e-4) {
    phi1 = dt * (1 - x / 2 + x * x / 6);
    phi2 = dt * dt * (0.5 - x / 6 + x * x / 24);
  } else {
    phi1 = dt * -std::expm1(-x) / x;
    phi2 = dt * dt * (x + std::expm1(-x)) / (x * x);
  }
}

}  // namespace

void validate(const QuadrotorParams& p) {
  require(p.mass_kg > 0 && std::isfinite(p.mass_kg), "mass_kg", "positive");
  require(p.gravity > 0 && std::isfinite(p.gravity), "gravity", "positive");
  require(p.min_thrust_to_weight >= 0, "min_thrust_to_weight", ">= 0");
  require(p.max_thrust_to_weight >= p.min_thrust_to_weight && p.max_thrust_to_weight > 0 &&
              std::isfinite(p.max_thrust_to_weight),
          "max_thrust_to_weight", "positive and >= min_thrust_to_weight");
  require(p.max_tilt_rad > 0 && p.max_tilt_rad < kPi / 2, "max_tilt_rad", "in (0, pi/2)");
  require(p.attitude_time_constant_s >= 0 && std::isfinite(p.attitude_time_constant_s),
          "attitude_time_constant_s", ">= 0");
  require(p.max_tilt_rate_rad_s > 0, "max_tilt_rate_rad_s", "positive");
  require(p.max_yaw_rate_rad_s > 0, "max_yaw_rate_rad_s", "positive");
  require(p.linear_drag_per_s >= 0 && std::isfinite(p.linear_drag_per_s), "linear_drag_per_s",
          ">= 0");
}

Quadrotor::Quadrotor(QuadrotorParams params, QuadrotorState initial)
    : params_(params), state_(initial) {
  validate(params_);
  if (!(state_.attitude.norm() > kEps)) {
    throw std::invalid_argument("Quadrotor: initial attitude is not a rotation");
  }
  state_.attitude.normalize();
}

void Quadrotor::step(double dt, const AttitudeCommand& cmd) {
  if (!(dt > 0)) throw std::invalid_argument("Quadrotor::step: dt must be positive");
  const double g = params_.gravity;
  const double thrust = std::clamp(cmd.thrust_accel, params_.min_thrust_to_weight * g,
                                   params_.max_thrust_to_weight * g);

  const Eigen::Quaterniond target =
      cmd.attitude.norm() > kEps ? cmd.attitude.normalized() : state_.attitude;
  const Eigen::Vector3d z_now = state_.attitude * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d z_target =
      limit_tilt(target * Eigen::Vector3d::UnitZ(), params_.max_tilt_rad);
  const double yaw_now = yaw_of(state_.attitude);

  // Fraction of the error a first-order lag removes in dt, exact for any dt.
  const double tau = params_.attitude_time_constant_s;
  const double lag = tau > 0 ? -std::expm1(-dt / tau) : 1.0;

  // Tilt: the lag along the great circle toward the target, rate limited.
  const double tilt_error = std::atan2(z_now.cross(z_target).norm(), z_now.dot(z_target));
  const double tilt_step = std::min(lag * tilt_error, params_.max_tilt_rate_rad_s * dt);
  const Eigen::Vector3d axis = great_circle_axis(z_now, z_target);
  const Eigen::Vector3d z_mid = Eigen::AngleAxisd(tilt_step / 2, axis) * z_now;
  const Eigen::Vector3d z_next = Eigen::AngleAxisd(tilt_step, axis) * z_now;

  // Yaw: feed-forward rate plus the lag on the wrapped error (the short way round), rate limited.
  const double max_yaw_step = params_.max_yaw_rate_rad_s * dt;
  const double yaw_step = std::clamp(cmd.yaw_rate * dt + lag * wrap_angle(yaw_of(target) - yaw_now),
                                     -max_yaw_step, max_yaw_step);
  const Eigen::Quaterniond attitude_next = attitude_from(z_next, yaw_now + yaw_step);

  // Thrust and attitude are held over the step, the thrust axis at its mid-step direction
  // (second-order accurate); v' = u - k v then integrates exactly: stable for any dt.
  const Eigen::Vector3d u = thrust * z_mid - g * Eigen::Vector3d::UnitZ();
  double phi1 = 0;
  double phi2 = 0;
  drag_integrals(params_.linear_drag_per_s, dt, phi1, phi2);
  state_.position += state_.velocity * phi1 + u * phi2;
  state_.velocity = state_.velocity * (1 - params_.linear_drag_per_s * phi1) + u * phi1;

  const Eigen::AngleAxisd turn(state_.attitude.conjugate() * attitude_next);
  state_.angular_velocity_body = turn.axis() * (turn.angle() / dt);
  state_.attitude = attitude_next;
  state_.thrust_accel = thrust;
}

QuadrotorState Quadrotor::hovering_at(const Eigen::Vector3d& p, double yaw,
                                      const QuadrotorParams& params) {
  QuadrotorState s;
  s.position = p;
  s.attitude = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
  s.thrust_accel = params.gravity;
  return s;
}

void Quadrotor::stand_on(double ground_z) {
  if (state_.position.z() >= ground_z) return;
  state_.position.z() = ground_z;
  state_.velocity.z() = std::max(0.0, state_.velocity.z());
}

}  // namespace mpcde::sim
