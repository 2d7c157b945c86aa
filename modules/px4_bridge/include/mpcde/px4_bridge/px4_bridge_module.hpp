// The PX4 bridge's shell: a vehicle's MAVLink link on one side, the drone's bus on the other. In:
// the vehicle's estimate (published as ODOMETRY), its heartbeat, status and answers; the
// planner's SETPOINT, the operator's MISSION (the go) and FLIGHT_COMMAND. Out: the setpoint stream
// and commands to the vehicle, OFFBOARD_STATE, and every refusal and failsafe as a warning.
#pragma once

#include "mpcde/flight_command_t.hpp"
#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/mavlink/link.hpp"
#include "mpcde/mavlink/messages.hpp"
#include "mpcde/mission_v3_t.hpp"
#include "mpcde/px4_bridge/offboard_controller.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"

#include <optional>

namespace mpcde::px4_bridge {

struct Params {
  OffboardParams offboard;
  int system_id = 1;          // the bridge's own MAVLink system id (the vehicle's: a companion shares it)
  int component_id = 191;     // MAV_COMP_ID_ONBOARD_COMPUTER
  void declare(ParamSet& p);
};

class Px4BridgeModule : public Module {
 public:
  using Params = px4_bridge::Params;
  // LINK must outlive the module.
  Px4BridgeModule(ModuleContext context, Params params, mavlink::Link& link);

  // Reads what the vehicle sent, answers it, sends what is due. Returns whether bytes came.
  bool poll_link();
  // Process mode's watchdog: module time has stood still for STALLED_US of wall time (no stamp
  // from the vehicle or the planner). The state machine runs on at module time plus that, so
  // that a dead link, or an estimate that stopped while heartbeats go on, is noticed.
  void clock_stalled_for(int64_t stalled_us);
  const OffboardController& controller() const { return controller_; }
  int64_t setpoints_sent() const { return setpoints_sent_; }

 private:
  void on_setpoint(const flight_setpoint_t& msg);
  void on_mission(const mission_v3_t& msg);
  void on_flight_command(const flight_command_t& msg);
  void handle(const mavlink::MessageParser::Received& r);
  void run_controller(int64_t now);
  void publish_state(int64_t now);

  Params params_;
  mavlink::Link& link_;
  mavlink::Encoder encoder_;
  mavlink::MessageParser parser_;
  OffboardController controller_;
  int64_t refused_frames_ = 0;  // the parser's refusals already reported
  std::optional<mavlink::AttitudeQuaternion> attitude_;  // for LOCAL_POSITION_NED without ODOMETRY
  bool odometry_streamed_ = false;
  int64_t setpoints_sent_ = 0;
  int64_t last_state_utime_ = -1;
};

}  // namespace mpcde::px4_bridge
