// Quadrotor model for the simulator: point-mass translation driven by collective thrust along
// z_B, and an attitude that follows its command with a first-order lag under tilt-rate and
// yaw-rate limits. Recommended step: 1-2 ms (1 kHz or 500 Hz); stable up to at least 10 ms.
#pragma once

#include <Eigen/Geometry>

namespace mpcde::sim {

struct QuadrotorParams {
  double mass_kg = 0.8;                    // kg; thrust is handled per mass, this converts to N
  double gravity = 9.81;                   // m/s^2
  double max_thrust_to_weight = 2.5;       // collective thrust limit, in units of m*g
  double min_thrust_to_weight = 0.1;       // motors never stop in flight, in units of m*g
  double max_tilt_rad = 0.7;               // commanded tilt limit (z_B to W z), in (0, pi/2)
  double attitude_time_constant_s = 0.05;  // first-order lag of attitude behind its command
  double max_tilt_rate_rad_s = 8.0;        // rate limit on roll/pitch motion
  double max_yaw_rate_rad_s = 2.0;         // yaw rate limit
  double linear_drag_per_s = 0.05;         // a_drag = -k * v
};

// Throws std::invalid_argument naming the first field out of its range.
void validate(const QuadrotorParams& params);

struct QuadrotorState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m, W
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();               // m/s, W
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();     // B to W
  Eigen::Vector3d angular_velocity_body = Eigen::Vector3d::Zero();  // rad/s, B, last step's mean
  double thrust_accel = 0;  // collective thrust / mass applied in the last step, m/s^2
};

struct AttitudeCommand {
  double thrust_accel = 0;                                       // along z_B, m/s^2
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // desired, B to W
  double yaw_rate = 0;                                           // feed-forward, rad/s
};

class Quadrotor {
 public:
  // Throws std::invalid_argument for invalid PARAMS or a zero attitude quaternion.
  Quadrotor(QuadrotorParams params, QuadrotorState initial);

  // Advances the model by DT (s, > 0) with CMD held, clamped to the limits: thrust to
  // [min, max] x g, tilt to max_tilt (a command pointing straight down becomes level), and a
  // zero attitude quaternion holds the present attitude.
  void step(double dt, const AttitudeCommand& cmd);

  // Ground contact for a vehicle that takes off and lands (the simulator's MAVLink test vehicle):
  // its centre cannot go below GROUND_Z, where it stops falling.
  void stand_on(double ground_z);

  const QuadrotorState& state() const { return state_; }
  const QuadrotorParams& params() const { return params_; }

  // At rest at P with yaw YAW and hover thrust.
  static QuadrotorState hovering_at(const Eigen::Vector3d& p, double yaw,
                                    const QuadrotorParams& params);

 private:
  QuadrotorParams params_;
  QuadrotorState state_;
};

}  // namespace mpcde::sim
