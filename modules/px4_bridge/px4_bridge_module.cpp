#include "mpcde/px4_bridge/px4_bridge_module.hpp"

#include "mpcde/odometry_t.hpp"
#include "mpcde/offboard_state_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/messages.hpp"

#include <spdlog/spdlog.h>

namespace mpcde::px4_bridge {
namespace {

namespace mv = mavlink;
constexpr const char* kLinkSource = "MAVLINK";
constexpr int64_t kStatePeriodUs = 1000000;

odometry_t to_odometry(const VehicleEstimate& e) {
  odometry_t msg{};
  msg.utime = e.utime;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = e.attitude.toRotationMatrix();
  pose.translation() = e.position;
  msg.pose = to_pose(pose);
  for (int k = 0; k < 3; ++k) {
    msg.velocity[k] = e.velocity[k];
    msg.angular_velocity[k] = e.angular_velocity[k];
  }
  for (int k = 0; k < 9; ++k) msg.position_covariance[k] = e.position_covariance(k / 3, k % 3);
  return msg;
}

}  // namespace

void Params::declare(ParamSet& p) {
  OffboardParams& o = offboard;
  p.add("setpoint_rate_hz", o.setpoint_rate_hz, "Hz", 5, 250,
        "rate of the SET_POSITION_TARGET_LOCAL_NED stream (PX4 needs more than 2 Hz)")
      .add("link_timeout_s", o.link_timeout_s, "s", 0.2, 30, "no vehicle HEARTBEAT this long: the link is lost")
      .add("estimate_timeout_s", o.estimate_timeout_s, "s", 0.05, 10,
           "no vehicle estimate this long: the estimate is lost (in flight: land)")
      .add("setpoint_timeout_s", o.setpoint_timeout_s, "s", 0.05, 10,
           "no planner SETPOINT this long: stale, hold where the vehicle is")
      .add("stale_land_after_s", o.stale_land_after_s, "s", 0, 600, "holding on stale setpoints this long: land")
      .add("prestream_s", o.prestream_s, "s", 0.5, 30, "setpoints streamed before offboard is requested")
      .add("command_retry_s", o.command_retry_s, "s", 0.1, 10, "an unanswered command is sent again after this")
      .add("command_attempts", o.command_attempts, "", 1, 20, "tries of a command before its refusal is final")
      .add("takeoff_speed_mps", o.takeoff_speed_mps, "m/s", 0.1, 3, "climb rate of the takeoff")
      .add("takeoff_min_height_m", o.takeoff_min_height_m, "m", 0.1, 20,
           "the takeoff climbs at least this far above where it started")
      .add("takeoff_reached_m", o.takeoff_reached_m, "m", 0.01, 2,
           "this close below the takeoff height: the planner's setpoints are flown")
      .add("battery_low_percent", o.battery_low_percent, "%", 0, 100,
           "battery below this (SYS_STATUS): no takeoff, and a flight lands")
      .add("goal_stop_speed_mps", o.goal_stop_speed_mps, "m/s", 0, 5, "within the goal's tolerance and slower: land")
      .add("land_speed_mps", o.land_speed_mps, "m/s", 0.1, 3,
           "descent on the bridge's own setpoints when the vehicle refuses NAV_LAND (then it disarms on the ground)")
      .add("target_system", o.target_system, "", 1, 255, "the vehicle's MAVLink system id")
      .add("target_component", o.target_component, "", 0, 255, "its autopilot's component id")
      .add("system_id", system_id, "", 1, 255, "the bridge's MAVLink system id")
      .add("component_id", component_id, "", 1, 255, "the bridge's component id (191: onboard computer)");
}

Px4BridgeModule::Px4BridgeModule(ModuleContext context, Params params, mv::Link& link)
    : Module("px4_bridge", context),
      params_(params),
      link_(link),
      encoder_(uint8_t(params.system_id), uint8_t(params.component_id)),
      controller_(params.offboard) {
  subscribe(channels::kSetpoint, &Px4BridgeModule::on_setpoint);
  subscribe(channels::kMission, &Px4BridgeModule::on_mission);
  subscribe(channels::kFlightCommand, &Px4BridgeModule::on_flight_command);
}

void Px4BridgeModule::on_setpoint(const flight_setpoint_t& msg) {
  const std::optional<setpoint::Setpoint> sp = setpoint::from_message(msg);
  if (!sp) throw BadInput("a setpoint with a value not finite or an unknown mode");
  const int64_t now = std::max(now_utime(), msg.utime);
  controller_.on_setpoint(now, *sp);
  run_controller(now);
}

void Px4BridgeModule::on_mission(const mission_v3_t& msg) {
  if (const std::string why = mission_problem(msg); !why.empty()) throw BadInput(why);
  controller_.on_mission(msg.utime, Eigen::Vector3d(msg.goal[0], msg.goal[1], msg.goal[2]), msg.goal_tolerance_m);
  run_controller(std::max(now_utime(), msg.utime));
}

void Px4BridgeModule::on_flight_command(const flight_command_t& msg) {
  if (msg.command != flight_command_t::COMMAND_LAND) throw BadInput("unknown command " + std::to_string(msg.command));
  controller_.request_land(msg.utime, "the operator's land command");
  run_controller(std::max(now_utime(), msg.utime));
}

bool Px4BridgeModule::poll_link() {
  const std::vector<uint8_t> bytes = link_.receive();
  if (bytes.empty()) {
    run_controller(now_utime());
    return false;
  }
  for (const auto& r : parser_.feed(bytes.data(), bytes.size())) handle(r);
  const int64_t refused = parser_.counts().rejected();
  for (; refused_frames_ < refused; ++refused_frames_) reject(kLinkSource, parser_.last_problem());
  run_controller(now_utime());
  return true;
}

void Px4BridgeModule::clock_stalled_for(int64_t stalled_us) { run_controller(now_utime() + stalled_us); }

void Px4BridgeModule::handle(const mv::MessageParser::Received& r) {
  // Only the autopilot speaks for the vehicle (a ground station on the same link does not).
  if (r.system_id != params_.offboard.target_system ||
      (params_.offboard.target_component != 0 && r.component_id != params_.offboard.target_component)) {
    return;
  }
  const std::string source = std::string(kLinkSource) + " " + mv::name_of(r.message);
  std::string why;
  std::optional<VehicleEstimate> estimate;
  if (const auto* odom = std::get_if<mv::Odometry>(&r.message)) {
    odometry_streamed_ = true;
    estimate = estimate_from(*odom, &why);
  } else if (const auto* att = std::get_if<mv::AttitudeQuaternion>(&r.message)) {
    attitude_ = *att;
    return;
  } else if (const auto* pos = std::get_if<mv::LocalPositionNed>(&r.message)) {
    if (odometry_streamed_ || !attitude_) return;  // ODOMETRY, when it comes, is the estimate
    estimate = estimate_from(*pos, *attitude_, &why);
  } else {
    const int64_t now = now_utime();
    std::visit([&](const auto& m) {
      using M = std::decay_t<decltype(m)>;
      if constexpr (std::is_same_v<M, mv::Heartbeat>) {
        if (m.autopilot != mv::mav_autopilot::kInvalid) controller_.on_heartbeat(now, m);
      } else if constexpr (std::is_same_v<M, mv::SysStatus>) {
        controller_.on_sys_status(now, m);
      } else if constexpr (std::is_same_v<M, mv::ExtendedSysState>) {
        controller_.on_extended_sys_state(now, m);
      } else if constexpr (std::is_same_v<M, mv::CommandAck>) {
        controller_.on_command_ack(now, m);
      } else if constexpr (std::is_same_v<M, mv::StatusText>) {
        spdlog::info("[drone {} px4_bridge] vehicle says: {}", drone_id(), m.text_string());
      }
    }, r.message);
    return;
  }
  if (!estimate) {
    reject(source, why);
    return;
  }
  if (!accept_external(source, estimate->utime)) return;
  controller_.on_estimate(estimate->utime, *estimate);
  publish(channels::kOdometry, to_odometry(*estimate));
}

void Px4BridgeModule::run_controller(int64_t now) {
  for (const mv::Message& m : controller_.tick(now)) {
    if (std::holds_alternative<mv::SetPositionTargetLocalNed>(m)) ++setpoints_sent_;
    link_.send(encoder_.encode(m));
  }
  bool changed = false;
  for (const auto& t : controller_.take_transitions()) {
    changed = true;
    const std::string line = std::string(state_name(t.from)) + " -> " + state_name(t.to) +
                             (t.reason.empty() ? "" : ": " + t.reason);
    const bool trouble = t.to == State::kHold || t.to == State::kRefused || t.to == State::kPilotControl ||
                         t.to == State::kLinkLost || (t.to == State::kLanding && t.reason != "at the goal") ||
                         (t.to == State::kWaitVehicle && !t.reason.empty());
    if (trouble) {
      warn(std::string(state_name(t.to)) + ": " + t.reason);
    } else {
      spdlog::info("[drone {} px4_bridge] {:.2f} s: {}", drone_id(), double(t.utime) / 1e6, line);
    }
  }
  if (changed || last_state_utime_ < 0 || now - last_state_utime_ >= kStatePeriodUs) publish_state(now);
}

void Px4BridgeModule::publish_state(int64_t now) {
  offboard_state_t msg{};
  msg.utime = now;
  msg.state = state_name(controller_.state());
  msg.reason = controller_.reason();
  msg.vehicle_armed = controller_.vehicle_armed();
  msg.vehicle_custom_mode = int32_t(controller_.vehicle_custom_mode());
  msg.battery_percent = int8_t(controller_.battery_percent());
  msg.setpoints_sent = setpoints_sent_;
  publish(channels::kOffboardState, msg);
  last_state_utime_ = now;
}

}  // namespace mpcde::px4_bridge
