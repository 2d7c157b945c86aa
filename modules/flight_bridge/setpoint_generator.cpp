#include "mpcde/flight_bridge/setpoint_generator.hpp"

#include "mpcde/geometry/angles.hpp"
#include "mpcde/runtime/messages.hpp"

#include <algorithm>
#include <cmath>

namespace mpcde::flight_bridge {

using geometry::wrap_angle;

void SetpointGenerator::set_odometry(int64_t utime, const Eigen::Vector3d& position,
                                     const Eigen::Vector3d& velocity, double yaw) {
  if (!odometry_utime_) last_yaw_ = yaw;
  odometry_utime_ = utime;
  odometry_position_ = position;
  odometry_velocity_ = velocity;
}

void SetpointGenerator::set_trajectory(trajectory::PolynomialTrajectory trajectory) {
  set_planner_alive(trajectory.start_utime());
  trajectory_ = std::move(trajectory);
  brake_.reset();
}

void SetpointGenerator::set_planner_alive(int64_t utime) {
  planner_utime_ = std::max(planner_utime_.value_or(utime), utime);
}

void SetpointGenerator::set_yaw_plan(YawPlan plan) { yaw_plan_ = std::move(plan); }

std::optional<double> SetpointGenerator::planned_yaw(int64_t now, double* rate) const {
  if (!yaw_plan_ || yaw_plan_->yaw.empty()) return std::nullopt;
  const YawPlan& plan = *yaw_plan_;
  const double t = utime_to_seconds(now - plan.start_utime);
  const double horizon = plan.step_s * double(plan.yaw.size() - 1);
  if (t < 0 || t > horizon + params_.yaw_plan_timeout_s) return std::nullopt;
  const double s = std::min(t, horizon) / plan.step_s;
  const std::size_t k = std::min(std::size_t(s), plan.yaw.size() - 1);
  if (k + 1 >= plan.yaw.size()) {
    *rate = 0;
    return plan.yaw.back();
  }
  // Interpolate along the short way round.
  const double f = s - double(k);
  const double delta = wrap_angle(plan.yaw[k + 1] - plan.yaw[k]);
  *rate = plan.yaw_rate[k] + f * (plan.yaw_rate[k + 1] - plan.yaw_rate[k]);
  return wrap_angle(plan.yaw[k] + f * delta);
}

Command SetpointGenerator::holding(const Eigen::Vector3d& position, const std::string& reason) const {
  Command sp;
  sp.position = position;
  sp.velocity = sp.acceleration = sp.jerk = Eigen::Vector3d::Zero();
  sp.yaw = last_yaw_;
  sp.yaw_rate = 0;
  sp.mode = Mode::kHover;
  sp.reason = reason;
  return sp;
}

Command SetpointGenerator::braking(int64_t now, const std::string& reason) {
  // From where the drone is, as it moves: an expired trajectory's end state is where the flight
  // was meant to be, not where it is.
  if (!brake_) brake_ = Brake{now, odometry_position_, odometry_velocity_};
  const double speed = brake_->velocity.norm();
  const double stop_time = speed / params_.brake_decel_mps2;
  const double t = std::min(utime_to_seconds(now - brake_->start_utime), stop_time);
  if (speed < 1e-6 || t >= stop_time) {
    const Eigen::Vector3d stop = speed < 1e-6 ? brake_->position
                                              : Eigen::Vector3d(brake_->position + brake_->velocity * stop_time / 2);
    return holding(stop, reason);
  }
  const Eigen::Vector3d direction = brake_->velocity / speed;
  Command sp;
  sp.position = brake_->position + direction * (speed * t - 0.5 * params_.brake_decel_mps2 * t * t);
  sp.velocity = direction * (speed - params_.brake_decel_mps2 * t);
  sp.acceleration = -direction * params_.brake_decel_mps2;
  sp.jerk = Eigen::Vector3d::Zero();
  sp.yaw = last_yaw_;
  sp.yaw_rate = 0;
  sp.mode = Mode::kBrake;
  sp.reason = reason;
  return sp;
}

void SetpointGenerator::end_failsafe() {
  failsafe_since_.reset();
  land_from_.reset();
}

Command SetpointGenerator::escalated(int64_t now, Command sp, bool lands) {
  if (!lands) {
    end_failsafe();
    return sp;
  }
  if (!failsafe_since_) failsafe_since_ = now;
  if (utime_to_seconds(now - *failsafe_since_) < params_.land_after_s) return sp;
  if (!land_from_) land_from_ = sp.position;
  const double descent_s = utime_to_seconds(now - *failsafe_since_) - params_.land_after_s;
  const double z = std::max(params_.land_height_m, land_from_->z() - params_.land_speed_mps * descent_s);
  const bool landed = z <= params_.land_height_m;
  Command land =
      holding({land_from_->x(), land_from_->y(), z}, sp.reason + (landed ? "; landed" : "; landing"));
  land.velocity.z() = landed ? 0.0 : -params_.land_speed_mps;
  land.mode = Mode::kLand;
  return land;
}

std::optional<Command> SetpointGenerator::update(int64_t now) {
  if (!odometry_utime_) return std::nullopt;
  if (utime_to_seconds(now - *odometry_utime_) > params_.odometry_timeout_s) {
    brake_.reset();
    return escalated(now, holding(odometry_position_, "odometry stale"), true);
  }
  const bool planner_silent =
      planner_utime_ && utime_to_seconds(now - *planner_utime_) > params_.planner_timeout_s;
  if (planner_silent) return escalated(now, braking(now, "planner silent"), true);
  // The planner lives (or never was heard of): hover however long, not land.
  if (!trajectory_) {  // hover where the first odometry found the drone
    if (!brake_) brake_ = Brake{now, odometry_position_, Eigen::Vector3d::Zero()};
    return escalated(now, holding(brake_->position, "no trajectory"), false);
  }
  if (now > trajectory_->end_utime()) return escalated(now, braking(now, "trajectory expired"), false);
  end_failsafe();
  const auto state = trajectory_->at_utime(now);
  Command sp;
  sp.position = state.position;
  sp.velocity = state.velocity;
  sp.acceleration = state.acceleration;
  sp.jerk = state.jerk;
  sp.mode = Mode::kTrack;
  double rate = 0;
  if (auto yaw = planned_yaw(now, &rate)) {
    sp.yaw = *yaw;
    sp.yaw_rate = rate;
  } else if (state.velocity.head<2>().norm() > params_.heading_min_speed_mps) {
    sp.yaw = std::atan2(state.velocity.y(), state.velocity.x());
    sp.yaw_rate = 0;
  } else {
    sp.yaw = last_yaw_;
    sp.yaw_rate = 0;
  }
  last_yaw_ = sp.yaw;
  return sp;
}

}  // namespace mpcde::flight_bridge
