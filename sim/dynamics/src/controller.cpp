#include "mpcde/sim/controller.hpp"

#include "mpcde/sim/attitude.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mpcde::sim {
namespace {

constexpr double kEps = 1e-9;

void require(bool ok, const char* field, const char* range) {
  if (!ok) throw std::invalid_argument(std::string("ControllerGains.") + field + " must be " + range);
}

bool non_negative(const Eigen::Vector3d& v) { return v.allFinite() && (v.array() >= 0).all(); }

}  // namespace

void validate(const ControllerGains& g) {
  require(non_negative(g.kp), "kp", "finite and >= 0");
  require(non_negative(g.kv), "kv", "finite and >= 0");
  require(g.max_accel > 0 && std::isfinite(g.max_accel), "max_accel", "positive");
  require(g.max_position_error > 0, "max_position_error", "positive");
}

TrackingController::TrackingController(ControllerGains gains, QuadrotorParams params)
    : gains_(gains), params_(params) {
  validate(gains_);
  validate(params_);
}

Eigen::Vector3d TrackingController::limit(const Eigen::Vector3d& a) const {
  const double g = params_.gravity;
  const double thrust_min = params_.min_thrust_to_weight * g;
  const double thrust_max = params_.max_thrust_to_weight * g;
  const double cap = gains_.max_accel;
  // Vertical first: altitude keeps what it asks for within the cap and the thrust range ...
  const double a_z = std::clamp(std::clamp(a.z(), -cap, cap) + g, thrust_min, thrust_max);
  // ... and the horizontal part gets what the tilt limit, the thrust limit and the cap leave.
  const double dz = a_z - g;
  const double h_max = std::min({a_z * std::tan(params_.max_tilt_rad),
                                 std::sqrt(thrust_max * thrust_max - a_z * a_z),
                                 std::sqrt(std::max(0.0, cap * cap - dz * dz))});
  Eigen::Vector2d h = a.head<2>();
  const double n = std::hypot(h.x(), h.y());  // no overflow for huge demands
  if (n > h_max) h *= h_max / n;
  return {h.x(), h.y(), a_z};
}

AttitudeCommand TrackingController::compute(const QuadrotorState& state, const Setpoint& sp) const {
  Eigen::Vector3d e_p = sp.position - state.position;
  const double e_norm = e_p.stableNorm();  // no overflow for huge errors
  if (e_norm > gains_.max_position_error) e_p *= gains_.max_position_error / e_norm;
  const Eigen::Vector3d e_v = sp.velocity - state.velocity;

  // Feedback, plus feed-forward of the reference acceleration and of the model's linear drag at
  // the reference velocity (the feedback absorbs the drag of the velocity error).
  const Eigen::Vector3d a_demand = sp.acceleration + params_.linear_drag_per_s * sp.velocity +
                                gains_.kp.cwiseProduct(e_p) + gains_.kv.cwiseProduct(e_v);
  // The thrust axis lags its command by the attitude time constant, so the attitude is aimed at
  // the acceleration that far ahead (jerk feed-forward); the thrust serves the present demand.
  const Eigen::Vector3d a_now = limit(a_demand);
  const Eigen::Vector3d a_aim = limit(a_demand + params_.attitude_time_constant_s * sp.jerk);

  // limit() keeps a_aim within max_tilt of W z, so z_B,d is never horizontal and the attitude
  // from it and the yaw is well defined; a_aim is zero only when zero thrust is allowed.
  const double n = a_aim.norm();
  const Eigen::Vector3d z_d = n > kEps ? Eigen::Vector3d(a_aim / n) : Eigen::Vector3d::UnitZ();

  const double g = params_.gravity;
  AttitudeCommand cmd;
  cmd.attitude = attitude_from(z_d, sp.yaw);
  cmd.thrust_accel = std::clamp(a_now.dot(state.attitude * Eigen::Vector3d::UnitZ()),
                                params_.min_thrust_to_weight * g, params_.max_thrust_to_weight * g);
  cmd.yaw_rate = sp.yaw_rate;
  return cmd;
}

}  // namespace mpcde::sim
