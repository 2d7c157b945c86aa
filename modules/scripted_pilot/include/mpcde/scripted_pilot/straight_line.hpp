// A straight flight from a start to a goal with a trapezoidal speed profile: the scripted
// stand-in for the planners, used by simulator tests, benchmarks and as the dumbest baseline.
#pragma once

#include "mpcde/setpoint/setpoint.hpp"

#include <Eigen/Core>

namespace mpcde::scripted_pilot {

using setpoint::Setpoint;

class StraightLine {
 public:
  // Rest to rest from START to GOAL within MAX_SPEED (m/s) and MAX_ACCEL (m/s^2), heading along
  // the line (START_YAW if the line is shorter than a centimetre).
  StraightLine(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double max_speed,
               double max_accel, double start_yaw);
  // The setpoint T seconds after the start (clamped to [0, duration]).
  Setpoint sample(double t) const;  // mode kTrack
  double duration() const { return duration_; }
  const Eigen::Vector3d& goal() const { return goal_; }

 private:
  double distance_at(double t, double* speed, double* accel) const;

  Eigen::Vector3d start_, goal_, direction_;
  double length_, speed_, accel_, ramp_time_, duration_, yaw_;
};

}  // namespace mpcde::scripted_pilot
