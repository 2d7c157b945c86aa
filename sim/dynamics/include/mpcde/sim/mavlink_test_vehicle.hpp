// A TEST VEHICLE, not PX4: the autopilot's side of a MAVLink offboard link, as the simulator plays
// it for a drone flown through mpcde-px4-bridge (`bridge: mavlink`), and as the bridge's tests fly
// against. It follows PX4's documented offboard rules (docs.px4.io, "Offboard Mode"; parameters
// COM_OF_LOSS_T, MPC_LAND_SPEED, COM_DISARM_LAND): offboard is refused without a setpoint stream
// faster than 2 Hz and dropped (to a hold) when the stream stops; arming is refused on a low
// battery, without an estimate or outside offboard and hold; NAV_LAND descends, lands and
// disarms. The physics is the simulator's; this class only decides what the vehicle is told to fly.
#pragma once

#include "mpcde/mavlink/messages.hpp"
#include "mpcde/setpoint/setpoint.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::sim {

struct TestVehicleParams {
  double offboard_min_rate_hz = 2;        // Hz: the stream needed to enter offboard
  double offboard_loss_s = 0.5;           // s: the stream stopped this long: offboard dropped, hold
  double land_speed_mps = 0.7;            // m/s: MPC_LAND_SPEED
  double disarm_after_land_s = 2;         // s: COM_DISARM_LAND
  double battery_start_percent = 100;     // %
  double battery_drain_percent_per_s = 0.05;  // %/s while armed (about 30 min of flight)
  double arm_min_battery_percent = 15;    // %: arming refused below
  double heartbeat_rate_hz = 1;           // Hz: HEARTBEAT, SYS_STATUS, EXTENDED_SYS_STATE
  int system_id = 1;
  int component_id = 1;
};

// The vehicle's estimate in W, as the simulator's odometry model measures it.
struct TestVehicleEstimate {
  int64_t utime = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // B -> W
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();    // B
};

class MavlinkTestVehicle {
 public:
  enum class Mode { kHold, kOffboard, kLand };

  // Resting on the ground at GROUND_POSITION (its centre, in W), facing YAW.
  MavlinkTestVehicle(TestVehicleParams params, const Eigen::Vector3d& ground_position, double yaw);

  // A message from the companion at NOW; what the vehicle answers goes to REPLIES.
  void receive(int64_t now, const mavlink::Message& msg, std::vector<mavlink::Message>& replies);
  // What the vehicle's controller flies at NOW from where it is (runs the rules: the stream's
  // loss, touchdown, disarming after landing, the battery).
  setpoint::Setpoint command(int64_t now, const Eigen::Vector3d& position, double yaw, double vertical_speed);
  // The vehicle's estimate as ODOMETRY (local NED, velocity in body FRD, as PX4 sends it).
  mavlink::Odometry odometry(const TestVehicleEstimate& e);
  // HEARTBEAT, SYS_STATUS and EXTENDED_SYS_STATE when due at NOW, and the STATUSTEXTs since.
  std::vector<mavlink::Message> telemetry(int64_t now);

  bool armed() const { return armed_; }
  // Disarmed on the ground: the physics holds it still.
  bool resting() const { return !armed_ && on_ground_; }
  Mode mode() const { return mode_; }
  double battery_percent() const { return battery_percent_; }
  double ground_z() const { return ground_z_; }  // m: its centre's height standing on the ground
  void set_battery_percent(double p) { battery_percent_ = p; }
  // What it said (STATUSTEXT), oldest first, for the simulator's log.
  std::vector<std::string> take_events();

 private:
  void say(uint8_t severity, const std::string& text);
  uint32_t custom_mode() const;
  bool stream_alive(int64_t now) const;
  void enter(Mode m, int64_t now);
  uint8_t answer(int64_t now, const mavlink::CommandLong& c);

  TestVehicleParams params_;
  Mode mode_ = Mode::kHold;
  bool armed_ = false;
  bool on_ground_ = true;
  double battery_percent_;
  int64_t last_utime_ = -1;
  std::deque<int64_t> setpoint_times_;        // arrivals within the last second
  std::optional<setpoint::Setpoint> offboard_;  // newest offboard setpoint, in W
  setpoint::Setpoint hold_;                   // where hold and land keep it
  int64_t touchdown_utime_ = -1;
  int64_t next_telemetry_utime_ = 0;
  bool has_estimate_ = false;
  std::vector<mavlink::Message> pending_;      // STATUSTEXT, sent with the next telemetry
  std::vector<std::string> events_;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  double yaw_ = 0;
  double ground_z_;  // m, its centre's height when it stands on the ground
};

}  // namespace mpcde::sim
