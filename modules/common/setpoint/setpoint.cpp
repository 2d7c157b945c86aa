#include "mpcde/setpoint/setpoint.hpp"

#include <cmath>

namespace mpcde::setpoint {

flight_setpoint_t to_message(const Setpoint& sp, int64_t utime) {
  flight_setpoint_t out{};
  out.utime = utime;
  for (int i = 0; i < 3; ++i) {
    out.position[i] = sp.position[i];
    out.velocity[i] = sp.velocity[i];
    out.acceleration[i] = sp.acceleration[i];
    out.jerk[i] = sp.jerk[i];
  }
  out.yaw = sp.yaw;
  out.yaw_rate = sp.yaw_rate;
  out.mode = sp.mode == Mode::kTrack   ? flight_setpoint_t::MODE_TRACK
             : sp.mode == Mode::kBrake ? flight_setpoint_t::MODE_BRAKE
             : sp.mode == Mode::kLand  ? flight_setpoint_t::MODE_LAND
                                       : flight_setpoint_t::MODE_HOVER;
  return out;
}

std::optional<Setpoint> from_message(const flight_setpoint_t& msg) {
  Setpoint sp;
  for (int i = 0; i < 3; ++i) {
    sp.position[i] = msg.position[i];
    sp.velocity[i] = msg.velocity[i];
    sp.acceleration[i] = msg.acceleration[i];
    sp.jerk[i] = msg.jerk[i];
  }
  sp.yaw = msg.yaw;
  sp.yaw_rate = msg.yaw_rate;
  if (!sp.position.allFinite() || !sp.velocity.allFinite() || !sp.acceleration.allFinite() ||
      !sp.jerk.allFinite() || !std::isfinite(sp.yaw) || !std::isfinite(sp.yaw_rate)) {
    return std::nullopt;
  }
  switch (msg.mode) {
    case flight_setpoint_t::MODE_TRACK: sp.mode = Mode::kTrack; break;
    case flight_setpoint_t::MODE_HOVER: sp.mode = Mode::kHover; break;
    case flight_setpoint_t::MODE_BRAKE: sp.mode = Mode::kBrake; break;
    case flight_setpoint_t::MODE_LAND: sp.mode = Mode::kLand; break;
    default: return std::nullopt;
  }
  return sp;
}

}  // namespace mpcde::setpoint
