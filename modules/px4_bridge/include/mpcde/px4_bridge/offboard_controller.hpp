// The flight's state machine on the companion computer's side of PX4's offboard mode, with no
// I/O: MAVLink messages and the planner's setpoints in (with the time they arrived, in the drone's
// clock), the MAVLink messages due out. PX4's rules it respects (docs.px4.io, "Offboard Mode"):
// setpoints must stream faster than 2 Hz before offboard is requested and all the time after; the
// vehicle may refuse offboard or arming and may leave offboard on its own (then the pilot, or its
// own failsafe, has the vehicle, and the bridge does not take it back).
#pragma once

#include "mpcde/mavlink/messages.hpp"
#include "mpcde/setpoint/setpoint.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::px4_bridge {

struct OffboardParams {
  double setpoint_rate_hz = 50;        // Hz: SET_POSITION_TARGET_LOCAL_NED stream
  double heartbeat_rate_hz = 1;        // Hz: the bridge's own HEARTBEAT
  double link_timeout_s = 1.5;         // s: no vehicle HEARTBEAT this long: the link is lost
  double estimate_timeout_s = 0.5;     // s: no estimate this long: the estimate is lost
  double setpoint_timeout_s = 0.5;     // s: no planner SETPOINT this long: stale, hold
  double stale_land_after_s = 3;       // s: holding on stale setpoints this long: land
  double prestream_s = 1;              // s: setpoints streamed before offboard is requested
  double command_retry_s = 1;          // s: an unanswered command is sent again after this
  int command_attempts = 3;            // tries of a command before its refusal is final
  double takeoff_speed_mps = 1;        // m/s: climb rate of the takeoff setpoints
  double takeoff_min_height_m = 0.5;   // m: the takeoff climbs at least this far
  double takeoff_reached_m = 0.1;      // m: this close to the takeoff height: the planner flies
  double battery_low_percent = 20;     // %: below it no takeoff, and a flight lands
  double goal_stop_speed_mps = 0.2;    // m/s: at the goal and slower: land
  double land_speed_mps = 0.5;         // m/s: descent on its own setpoints when the vehicle refuses NAV_LAND
  int target_system = 1;               // the vehicle's MAVLink system id
  int target_component = 1;            // its autopilot's component id
};

// The vehicle's estimate in mpcde's frames (W, B), as the bridge publishes it on ODOMETRY.
struct VehicleEstimate {
  int64_t utime = 0;                                            // us, the vehicle's clock
  Eigen::Vector3d position = Eigen::Vector3d::Zero();           // m, in W
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();           // m/s, in W
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // B -> W
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();   // rad/s, in B
  Eigen::Matrix3d position_covariance = Eigen::Matrix3d::Zero();  // m^2, in W (zero: unknown)
};

// The estimate an ODOMETRY (local NED, body FRD) carries; nullopt with WHY set when it cannot be
// used (a frame not local, a value not finite, a zero quaternion).
std::optional<VehicleEstimate> estimate_from(const mavlink::Odometry& odom, std::string* why);
// The same from LOCAL_POSITION_NED and the newest ATTITUDE_QUATERNION (PX4's default streams).
std::optional<VehicleEstimate> estimate_from(const mavlink::LocalPositionNed& position,
                                             const mavlink::AttitudeQuaternion& attitude, std::string* why);
// SP (in W) as PX4's offboard setpoint: position, velocity, acceleration, yaw and yaw rate.
mavlink::SetPositionTargetLocalNed setpoint_message(const setpoint::Setpoint& sp, int64_t utime,
                                                    const OffboardParams& params);

enum class State {
  kWaitVehicle,    // no heartbeat or no estimate yet
  kStandby,        // streaming setpoints where the vehicle is; waiting for the mission
  kRequestOffboard,
  kArming,
  kTakeoff,        // climbing to the mission's height on the bridge's own setpoints
  kFly,            // the planner's setpoints
  kHold,           // the planner's setpoints stale: holding where the vehicle was
  kLanding,        // NAV_LAND sent: PX4 lands and disarms (refused: down on its own setpoints)
  kLanded,         // on the ground, disarmed, after a flight
  kRefused,        // the vehicle refused offboard or arming, or no takeoff (battery low)
  kPilotControl,   // the vehicle left offboard or disarmed on its own: the bridge stands by
  kLinkLost,       // no heartbeat: PX4's own offboard-loss failsafe has the vehicle
};
const char* state_name(State s);

class OffboardController {
 public:
  explicit OffboardController(OffboardParams params);

  // The vehicle's messages at NOW (the drone's clock, us). Others than these are ignored.
  void on_heartbeat(int64_t now, const mavlink::Heartbeat& hb);
  void on_sys_status(int64_t now, const mavlink::SysStatus& status);
  void on_extended_sys_state(int64_t now, const mavlink::ExtendedSysState& state);
  void on_command_ack(int64_t now, const mavlink::CommandAck& ack);
  void on_estimate(int64_t now, const VehicleEstimate& estimate);
  // The planner's setpoint (flight_bridge's SETPOINT), in W.
  void on_setpoint(int64_t now, const setpoint::Setpoint& sp);
  // The operator's mission: the go. The takeoff climbs to the goal's height.
  void on_mission(int64_t now, const Eigen::Vector3d& goal, double goal_tolerance_m);
  // The operator's land command.
  void request_land(int64_t now, const std::string& why);

  // Checks every timeout at NOW and returns what is due out: the bridge's heartbeat, the
  // setpoint stream, a command (or its retry).
  std::vector<mavlink::Message> tick(int64_t now);

  State state() const { return state_; }
  // Why the state is what it is ("" when nothing went wrong).
  const std::string& reason() const { return reason_; }
  struct Transition {
    int64_t utime;
    State from, to;
    std::string reason;
  };
  // The transitions since the last call, oldest first.
  std::vector<Transition> take_transitions();
  bool vehicle_armed() const { return armed_; }
  uint32_t vehicle_custom_mode() const { return custom_mode_; }
  int battery_percent() const { return battery_percent_; }

 private:
  void go(int64_t now, State next, std::string reason = "");
  bool in_flight() const;
  bool offboard() const;
  void land(int64_t now, const std::string& why);
  // A command to send now and retry until acknowledged.
  void command(int64_t now, uint16_t id, float param1, float param2 = 0, float param3 = 0);
  // Sends the pending command (again), counting the attempt.
  void send_pending(int64_t now);
  bool link_up(int64_t now) const;
  bool estimate_fresh(int64_t now) const;
  void check_failsafes(int64_t now);
  void advance(int64_t now);
  setpoint::Setpoint hold_at(const VehicleEstimate& e) const;

  OffboardParams params_;
  State state_ = State::kWaitVehicle;
  std::string reason_;
  std::vector<Transition> transitions_;
  int64_t state_since_ = 0;

  // What the vehicle said last.
  int64_t heartbeat_utime_ = -1;
  bool armed_ = false;
  uint32_t custom_mode_ = 0;
  uint8_t landed_state_ = mavlink::mav_landed_state::kUndefined;
  int battery_percent_ = -1;
  std::optional<VehicleEstimate> estimate_;
  int64_t estimate_utime_ = -1;

  // The operator and the planner.
  std::optional<Eigen::Vector3d> goal_;
  double goal_tolerance_m_ = 0;
  std::optional<setpoint::Setpoint> planner_;
  int64_t planner_utime_ = -1;

  // The command in flight.
  struct Pending {
    uint16_t id = 0;
    float param1 = 0, param2 = 0, param3 = 0;
    int attempts = 0;
    int64_t sent_utime = -1;
    std::optional<uint8_t> result;  // the vehicle's answer
  };
  std::optional<Pending> pending_;
  std::vector<mavlink::Message> outbox_;

  setpoint::Setpoint hold_;           // the setpoint of standby and hold
  double takeoff_height_ = 0;         // m, z in W the takeoff climbs to
  setpoint::Setpoint takeoff_;        // the takeoff's setpoint, climbing
  int64_t stream_since_ = -1;         // when the setpoint stream began
  int64_t next_setpoint_utime_ = 0;
  int64_t next_heartbeat_utime_ = 0;
  bool descending_ = false;           // landing on its own setpoints (NAV_LAND refused)
  int64_t last_tick_utime_ = -1;
};

}  // namespace mpcde::px4_bridge
