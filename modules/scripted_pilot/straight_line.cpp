#include "mpcde/scripted_pilot/straight_line.hpp"

#include <algorithm>
#include <cmath>

namespace mpcde::scripted_pilot {

StraightLine::StraightLine(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                           double max_speed, double max_accel, double start_yaw)
    : start_(start), goal_(goal), accel_(max_accel) {
  const Eigen::Vector3d delta = goal - start;
  length_ = delta.norm();
  direction_ = length_ > 1e-9 ? Eigen::Vector3d(delta / length_) : Eigen::Vector3d::Zero();
  // A triangle profile when the line is too short to reach full speed.
  speed_ = std::min(max_speed, std::sqrt(length_ * max_accel));
  ramp_time_ = speed_ / max_accel;
  const double cruise = speed_ > 0 ? (length_ - speed_ * ramp_time_) / speed_ : 0.0;
  duration_ = 2 * ramp_time_ + std::max(0.0, cruise);
  const double horizontal = std::hypot(delta.x(), delta.y());
  yaw_ = horizontal > 0.01 ? std::atan2(delta.y(), delta.x()) : start_yaw;
}

double StraightLine::distance_at(double t, double* speed, double* accel) const {
  if (length_ <= 1e-9 || t <= 0) {
    *speed = *accel = 0;
    return 0;
  }
  if (t >= duration_) {
    *speed = *accel = 0;
    return length_;
  }
  if (t < ramp_time_) {
    *speed = accel_ * t;
    *accel = accel_;
    return 0.5 * accel_ * t * t;
  }
  const double braking_from = duration_ - ramp_time_;
  if (t < braking_from) {
    *speed = speed_;
    *accel = 0;
    return 0.5 * speed_ * ramp_time_ + speed_ * (t - ramp_time_);
  }
  const double left = duration_ - t;
  *speed = accel_ * left;
  *accel = -accel_;
  return length_ - 0.5 * accel_ * left * left;
}

Setpoint StraightLine::sample(double t) const {
  double speed = 0, accel = 0;
  const double s = distance_at(t, &speed, &accel);
  Setpoint sp;
  sp.mode = setpoint::Mode::kTrack;
  sp.position = start_ + direction_ * s;
  sp.velocity = direction_ * speed;
  sp.acceleration = direction_ * accel;
  sp.jerk = Eigen::Vector3d::Zero();
  sp.yaw = yaw_;
  sp.yaw_rate = 0;
  return sp;
}

}  // namespace mpcde::scripted_pilot
