#include "mpcde/flight_bridge/flight_bridge_module.hpp"

#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/messages.hpp"

#include <cmath>

namespace mpcde::flight_bridge {

void Params::declare(ParamSet& p) {
  p.add("setpoint_rate_hz", setpoint_rate_hz, "Hz", 10, 1000, "setpoint publication rate")
      .add("odometry_timeout_s", generator.odometry_timeout_s, "s", 0.01, 5,
           "odometry older than this: hold position and report")
      .add("yaw_plan_timeout_s", generator.yaw_plan_timeout_s, "s", 0, 5,
           "a yaw plan past its horizon by this: fly the trajectory's heading")
      .add("brake_decel_mps2", generator.brake_decel_mps2, "m/s^2", 0.1, 20,
           "deceleration when braking to a hover")
      .add("heading_min_speed_mps", generator.heading_min_speed_mps, "m/s", 0, 5,
           "below this speed the trajectory's heading is not followed")
      .add("planner_timeout_s", generator.planner_timeout_s, "s", 0.1, 60,
           "neither a trajectory nor the optimiser's status for this long: the planner is silent, "
           "brake from the measured state and hover")
      .add("land_after_s", generator.land_after_s, "s", 0, 600,
           "the planner silent or the odometry stale this long: land where the drone stopped")
      .add("land_speed_mps", generator.land_speed_mps, "m/s", 0.05, 5, "descent rate when landing")
      .add("land_height_m", generator.land_height_m, "m", -100, 100,
           "z in W at which the descent ends and the drone holds (above the floor)");
}

FlightBridgeModule::FlightBridgeModule(ModuleContext context, Params params)
    : Module("flight_bridge", context), params_(params), generator_(params.generator) {
  subscribe(channels::kOdometry, &FlightBridgeModule::on_odometry);
  subscribe(channels::kTrajectory, &FlightBridgeModule::on_trajectory);
  subscribe(channels::kYawPlan, &FlightBridgeModule::on_yaw_plan);
  subscribe(channels::status_channel("traj_optimizer"), &FlightBridgeModule::on_planner_status);
}

// Only the planner's sign of life: the setpoints keep the odometry's pace.
void FlightBridgeModule::on_planner_status(const module_status_t& msg) { generator_.set_planner_alive(msg.utime); }

void FlightBridgeModule::on_odometry(const odometry_t& msg) {
  if (const std::string why = odometry_gate_.check(msg); !why.empty()) throw BadInput(why);
  generator_.set_odometry(msg.utime, to_isometry(msg.pose).translation(),
                          Eigen::Vector3d(msg.velocity[0], msg.velocity[1], msg.velocity[2]),
                          yaw_of(msg.pose));
  publish_setpoint(msg.utime);
}

void FlightBridgeModule::on_trajectory(const polynomial_trajectory_t& msg) {
  std::string why;
  auto trajectory = trajectory::PolynomialTrajectory::from_message(msg, &why);
  if (!trajectory) throw BadInput(why);
  generator_.set_trajectory(std::move(*trajectory));
  // Without odometry, trajectories are what keeps module time moving: the watchdog still runs.
  publish_setpoint(msg.utime);
}

void FlightBridgeModule::on_yaw_plan(const yaw_plan_t& msg) {
  if (msg.num_steps < 1 || !(msg.step_s > 0) || !std::isfinite(msg.step_s)) {
    throw BadInput("yaw plan without steps or with a non-positive step");
  }
  for (int k = 0; k < msg.num_steps; ++k) {
    if (!std::isfinite(msg.yaw[k]) || !std::isfinite(msg.yaw_rate[k])) {
      throw BadInput("yaw plan with non-finite samples");
    }
  }
  generator_.set_yaw_plan(YawPlan{msg.utime, msg.step_s, msg.yaw, msg.yaw_rate});
  publish_setpoint(msg.utime);
}

void FlightBridgeModule::publish_setpoint(int64_t now) {
  const int64_t period = int64_t(1e6 / params_.setpoint_rate_hz);
  // A little under the period, so that jitter of the odometry clock never skips a setpoint.
  if (last_setpoint_utime_ >= 0 && now - last_setpoint_utime_ < period - period / 10) return;
  const auto sp = generator_.update(now);
  if (!sp) return;
  last_setpoint_utime_ = now;
  if (sp->reason != last_reason_ && !sp->reason.empty()) warn(sp->reason);
  last_reason_ = sp->reason;
  publish(channels::kSetpoint, setpoint::to_message(*sp, now));
}

}  // namespace mpcde::flight_bridge
