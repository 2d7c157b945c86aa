#include "mpcde/runtime/inputs.hpp"

#include "mpcde/runtime/messages.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpcde {

bool is_finite3(const double* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

bool within(const double* v, double bound) {
  return std::abs(v[0]) <= bound && std::abs(v[1]) <= bound && std::abs(v[2]) <= bound;
}

std::string odometry_problem(const odometry_t& msg, int64_t last_utime) {
  if (!is_finite(msg.pose) || !is_finite3(msg.velocity)) return "non-finite odometry";
  if (!within(msg.pose.position, kMaxPlausibleDistanceM) ||
      !within(msg.velocity, kMaxPlausibleSpeedMps)) {
    return "implausible odometry (a position beyond 100 km or a speed above 100 m/s)";
  }
  if (msg.utime < last_utime) return "odometry time went backwards";
  return "";
}

namespace {

// Whether the drone can have moved from A's position to B's in their time apart.
bool reachable(const odometry_t& a, const odometry_t& b) {
  const double dt = std::min(std::abs(utime_to_seconds(b.utime - a.utime)), kOdometryJumpMaxGapS);
  const Eigen::Vector3d pa(a.pose.position[0], a.pose.position[1], a.pose.position[2]);
  const Eigen::Vector3d pb(b.pose.position[0], b.pose.position[1], b.pose.position[2]);
  return (pb - pa).norm() <= kMaxPlausibleSpeedMps * dt + kOdometryJumpSlackM;
}

}  // namespace

std::string OdometryGate::check(const odometry_t& msg) {
  const int64_t last = accepted_ ? accepted_->utime : std::numeric_limits<int64_t>::min();
  if (std::string why = odometry_problem(msg, last); !why.empty()) return why;
  if (!accepted_ || reachable(*accepted_, msg)) {
    accepted_ = msg;
    jumped_.reset();
    agreeing_ = 0;
    return "";
  }
  agreeing_ = jumped_ && msg.utime > jumped_->utime && reachable(*jumped_, msg) ? agreeing_ + 1 : 1;
  jumped_ = msg;
  if (agreeing_ >= kOdometryJumpConfirmations) {
    accepted_ = msg;
    jumped_.reset();
    agreeing_ = 0;
    return "";
  }
  return "odometry position jumped farther than the drone can fly (" +
         std::to_string(agreeing_) + " of " + std::to_string(kOdometryJumpConfirmations) +
         " in a row to follow it)";
}

std::string mission_problem(const mission_v3_t& msg) {
  auto in_range = [](double x, double max) { return x >= kMinPlausibleLimit && x <= max; };
  if (!is_finite3(msg.goal) || !within(msg.goal, kMaxPlausibleDistanceM) ||
      !in_range(msg.max_velocity_mps, kMaxPlausibleSpeedMps) ||
      !in_range(msg.max_acceleration_mps2, kMaxPlausibleAccelerationMps2) ||
      !in_range(msg.max_yaw_rate_rad_s, kMaxPlausibleYawRateRadS) ||
      !in_range(msg.swarm_clearance_m, kMaxPlausibleClearanceM) || !(msg.goal_tolerance_m >= 0)) {
    return "mission with a non-finite or implausible goal, or limits outside [0.001, 100]";
  }
  if (msg.has_geofence) {
    if (!within(msg.geofence_min, kMaxPlausibleDistanceM) ||
        !within(msg.geofence_max, kMaxPlausibleDistanceM)) {
      return "mission with a non-finite or implausible geofence";
    }
    for (int axis = 0; axis < 3; ++axis) {
      if (!(msg.geofence_min[axis] < msg.geofence_max[axis])) {
        return "mission with an empty geofence (its least corner not below its greatest)";
      }
      if (!(msg.geofence_min[axis] <= msg.goal[axis] && msg.goal[axis] <= msg.geofence_max[axis])) {
        return "mission with its goal outside its geofence";
      }
    }
  }
  return "";
}

RateSchedule::RateSchedule(double rate_hz) : rate_hz_(rate_hz) {
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument("rate schedule: the rate must be positive and finite");
  }
}

bool RateSchedule::due(int64_t utime) {
  if (utime < next_utime_) return false;
  const int64_t period = seconds_to_utime(1.0 / rate_hz_);
  const bool on_schedule = next_utime_ + period > utime;  // false after a gap
  next_utime_ = on_schedule ? next_utime_ + period : utime + period;
  return true;
}

}  // namespace mpcde
