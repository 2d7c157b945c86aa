#include "mpcde/runtime/inputs.hpp"

#include "mpcde/runtime/messages.hpp"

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

std::string mission_problem(const mission_v2_t& msg) {
  auto in_range = [](double x, double max) { return x >= kMinPlausibleLimit && x <= max; };
  if (!is_finite3(msg.goal) || !within(msg.goal, kMaxPlausibleDistanceM) ||
      !in_range(msg.max_velocity_mps, kMaxPlausibleSpeedMps) ||
      !in_range(msg.max_acceleration_mps2, kMaxPlausibleAccelerationMps2) ||
      !in_range(msg.max_yaw_rate_rad_s, kMaxPlausibleYawRateRadS) ||
      !in_range(msg.swarm_clearance_m, kMaxPlausibleClearanceM) || !(msg.goal_tolerance_m >= 0)) {
    return "mission with a non-finite or implausible goal, or limits outside [0.001, 100]";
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
