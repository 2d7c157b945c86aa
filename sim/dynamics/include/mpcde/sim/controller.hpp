// Geometric tracking controller (Mellinger & Kumar 2011; Lee et al. 2010): turns a position /
// velocity / acceleration / jerk / yaw setpoint into the AttitudeCommand the Quadrotor model
// takes. Stateless; call it at the model's rate.
#pragma once

#include "mpcde/setpoint/setpoint.hpp"
#include "mpcde/sim/quadrotor.hpp"

#include <Eigen/Core>

namespace mpcde::sim {

using setpoint::Setpoint;  // what SETPOINT carries; the controller flies every mode alike

struct ControllerGains {
  // Per-axis PD gains; each axis is a second-order loop with w = sqrt(kp), zeta = kv / (2 w):
  // zeta ~ 0.82 (x, y) and ~ 0.88 (z), overshoot on a 1 m step ~ 1-3 %.
  Eigen::Vector3d kp{6.0, 6.0, 8.0};  // 1/s^2
  Eigen::Vector3d kv{4.0, 4.0, 5.0};  // 1/s
  // Cap on |a_d - g e3| (vertical first), below what the tilt and thrust limits allow.
  double max_accel = 10.0;  // m/s^2
  // The position error is clamped to this length, bounding the speed of a recovery from a
  // large error to about kp/kv times it (4.5 m/s in x, y) so the saturated loop cannot overshoot.
  double max_position_error = 3.0;  // m
};

// Throws std::invalid_argument naming the first field out of its range.
void validate(const ControllerGains& gains);

class TrackingController {
 public:
  // Throws std::invalid_argument for invalid GAINS or PARAMS.
  TrackingController(ControllerGains gains, QuadrotorParams params);

  // Command for STATE to track SP. Always finite and within the tilt and thrust limits.
  AttitudeCommand compute(const QuadrotorState& state, const Setpoint& sp) const;

  const ControllerGains& gains() const { return gains_; }

 private:
  // Desired acceleration including gravity from A (excluding it), capped vertical first.
  Eigen::Vector3d limit(const Eigen::Vector3d& a) const;

  ControllerGains gains_;
  QuadrotorParams params_;
};

}  // namespace mpcde::sim
