#include "mpcde/scripted_pilot/scripted_pilot_module.hpp"

#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/messages.hpp"

#include <cmath>
#include <limits>

namespace mpcde::scripted_pilot {
void Params::declare(ParamSet& p) {
  p.add("setpoint_rate_hz", setpoint_rate_hz, "Hz", 1, 1000, "setpoint publication rate");
}

ScriptedPilotModule::ScriptedPilotModule(ModuleContext context, Params params)
    : Module("scripted_pilot", context), params_(params) {
  subscribe(channels::kOdometry, &ScriptedPilotModule::on_odometry);
  subscribe(channels::kMission, &ScriptedPilotModule::on_mission);
}

void ScriptedPilotModule::on_mission(const mission_v3_t& msg) {
  if (const std::string why = mission_problem(msg); !why.empty()) throw BadInput(why);
  const bool same_goal = mission_ && Eigen::Vector3d(mission_->goal[0] - msg.goal[0],
                                                     mission_->goal[1] - msg.goal[1],
                                                     mission_->goal[2] - msg.goal[2])
                                             .norm() < 1e-6;
  mission_ = msg;
  if (!same_goal) line_.reset();  // a new line from the setpoint being held
}

void ScriptedPilotModule::on_odometry(const odometry_t& msg) {
  if (const std::string why = odometry_gate_.check(msg); !why.empty()) throw BadInput(why);
  if (!hold_) {
    hold_ = Setpoint{Eigen::Vector3d(msg.pose.position[0], msg.pose.position[1],
                                     msg.pose.position[2]),
                     Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                     yaw_of(msg.pose), 0.0, setpoint::Mode::kHover};
  }
  if (mission_ && !line_) {
    line_.emplace(hold_->position, Eigen::Vector3d(mission_->goal[0], mission_->goal[1],
                                                   mission_->goal[2]),
                  mission_->max_velocity_mps, mission_->max_acceleration_mps2, hold_->yaw);
    line_start_utime_ = msg.utime;
  }
  const int64_t period = int64_t(1e6 / params_.setpoint_rate_hz);
  // A little under the period, as the flight bridge does, so that odometry jitter never skips one.
  if (last_setpoint_utime_ >= 0 && msg.utime - last_setpoint_utime_ < period - period / 10) return;
  last_setpoint_utime_ = msg.utime;
  if (line_) hold_ = line_->sample(utime_to_seconds(msg.utime - line_start_utime_));
  publish(channels::kSetpoint, setpoint::to_message(*hold_, msg.utime));
}

}  // namespace mpcde::scripted_pilot
