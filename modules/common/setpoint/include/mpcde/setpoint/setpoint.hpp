// SETPOINT (flight_setpoint_t) as a value: what the flight bridge and the scripted pilot command
// and what a flight controller (the simulator's, a real autopilot's bridge) flies.
#pragma once

#include "mpcde/flight_setpoint_t.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>

namespace mpcde::setpoint {

enum class Mode { kTrack, kHover, kBrake, kLand };  // flight_setpoint_t's MODE_ constants

// A flat-output setpoint, in W.
struct Setpoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // m/s
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // m/s^2, feed-forward
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();          // m/s^3, feed-forward
  double yaw = 0;                                          // rad, heading of body x
  double yaw_rate = 0;                                     // rad/s, feed-forward
  Mode mode = Mode::kHover;
};

// The message for SP at UTIME.
flight_setpoint_t to_message(const Setpoint& sp, int64_t utime);

// The setpoint MSG carries; nullopt if a value is not finite or the mode is none of the MODE_
// constants (a controller keeps flying what it had).
std::optional<Setpoint> from_message(const flight_setpoint_t& msg);

}  // namespace mpcde::setpoint
