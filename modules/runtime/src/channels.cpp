#include "mpcde/runtime/channels.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>

namespace mpcde::channels {

std::string status_channel(const std::string& module) {
  std::string upper = module;
  std::transform(upper.begin(), upper.end(), upper.begin(),
                 [](unsigned char c) { return char(std::toupper(c)); });
  return kStatusPrefix + upper;
}

bool image_channel(const std::string& channel) { return channel == kDepth || channel == kRgb; }

const std::vector<ChannelSpec>& registry() {
  using B = BusKind;
  static const std::vector<ChannelSpec> table = {
      {kDepth, "depth_image_t", B::kDrone, "15 Hz (camera.rate_hz)", "sim", "depth_mapper, detector",
       false, "depth image with intrinsics and camera pose at capture (logged with log_images)", 250},
      {kRgb, "rgb_image_t", B::kDrone, "25 Hz (camera.rgb_rate_hz)", "sim", "detector", false,
       "RGB image aligned with the depth camera (logged with log_images)", 500},
      {kOdometry, "odometry_t", B::kDrone, "100 Hz", "sim, or px4_bridge (the vehicle's estimate)",
       "depth_mapper, yaw_planner, traj_optimizer, flight_bridge, scripted_pilot", true,
       "the drone's own state estimate"},
      {kMission, "mission_v3_t", B::kDrone, "1 Hz", "sim (the operator)",
       "traj_optimizer, yaw_planner, scripted_pilot", true,
       "this drone's goal and the flight's limits: speed, acceleration, yaw rate, C_s, the geofence"},
      {kLocalMap, "local_map_t", B::kDrone, "10 Hz", "depth_mapper", "yaw_planner, traj_optimizer",
       false, "robot-centred occupancy window, run-length encoded (logged with log.maps)", 750},
      {kDetections, "detection_list_t", B::kDrone, "25 Hz", "detector", "tracker", true,
       "neighbouring drones found in one RGB image, world positions"},
      {kTracks, "track_list_t", B::kDrone, "25 Hz", "tracker", "yaw_planner, traj_optimizer", true,
       "neighbour tracks with covariance and status"},
      {kYawPlan, "yaw_plan_t", B::kDrone, "10 Hz", "yaw_planner", "flight_bridge", true,
       "yaw profile over the planning horizon with mode and safety margin"},
      {kReplanRequest, "replan_request_t", B::kDrone, "on event", "yaw_planner", "traj_optimizer",
       true, "replan request of Alg. 1 line 13"},
      {kTrajectory, "polynomial_trajectory_t", B::kDrone, "on replan", "traj_optimizer",
       "yaw_planner, flight_bridge", true, "the MINCO trajectory being flown"},
      {kSetpoint, "flight_setpoint_t", B::kDrone, "50 Hz", "flight_bridge, scripted_pilot", "sim, or px4_bridge",
       true,
       "setpoint for the flight controller"},
      {kOffboardState, "offboard_state_t", B::kDrone, "on change and 1 Hz module time", "px4_bridge",
       "lcm-spy, log tools", true,
       "the PX4 bridge's flight state (standby, takeoff, fly, hold, landing, ...) and why"},
      {kFlightCommand, "flight_command_t", B::kDrone, "on command", "the operator (mpcde-px4-bridge --land)",
       "px4_bridge", true, "an operator's command to a drone behind the PX4 bridge: land"},
      {kSwarmTrajectoryOut, "shared_trajectory_t", B::kDrone, "on replan", "traj_optimizer",
       "sim (baseline comm models only)", true, "own trajectory offered for broadcast"},
      {kSwarmTrajectoryIn, "shared_trajectory_t", B::kDrone, "as delivered", "sim (fov, delayed, ideal)",
       "traj_optimizer (baselines)", true, "another drone's trajectory; never under comm: denied"},
      {kProcmanStatus, "procman_status_t", B::kDrone, "1 Hz wall clock and on order",
       "procman deputy", "procman CLI, sim (live: restarts in result.json), lcm-spy", true,
       "supervised commands: pid, state, restarts, CPU, RSS; the stamp of the order it answers"},
      {kProcmanOrder, "procman_order_t", B::kDrone, "on command",
       "procman CLI, mpcde run --live (exit)", "procman deputy", true, "start, stop, restart orders"},
      {std::string(kStatusPrefix) + "<MODULE>", "module_status_t", B::kDrone,
       "1 Hz module time", "every module", "lcm-spy, mpcde-replay", true,
       "counts of accepted, rejected and published messages, last error"},
      {status_channel("traj_optimizer"), "module_status_t", B::kDrone, "1 Hz module time",
       "traj_optimizer", "flight_bridge, lcm-spy, mpcde-replay", true,
       "the optimiser's status: also its sign of life to the flight bridge's failsafe"},
      {kWorldTruth, "world_truth_t", B::kWorld, "50 Hz", "sim", "log tools", true,
       "ground truth of every drone (world bus only)"},
      {kWorldObstacles, "world_obstacles_t", B::kWorld, "1 Hz", "sim", "log tools", true,
       "the static world (world bus only)"},
  };
  return table;
}

const std::vector<const ChannelSpec*>& streams() {
  static const std::vector<const ChannelSpec*> out = [] {
    std::vector<const ChannelSpec*> found;
    for (const ChannelSpec& spec : registry()) {
      if (spec.port_offset != 0) found.push_back(&spec);
    }
    return found;
  }();
  return out;
}

const ChannelSpec* find(const std::string& name) {
  for (const ChannelSpec& spec : registry()) {
    if (spec.name == name) return &spec;
  }
  if (name.rfind(kStatusPrefix, 0) == 0) return find(std::string(kStatusPrefix) + "<MODULE>");
  return nullptr;
}

std::string registry_markdown() {
  std::ostringstream out;
  out << "# Channel registry\n\n"
      << "Generated by `mpcde channels` from `modules/runtime/src/channels.cpp`; a test keeps the "
         "two equal.\nDrone-bus channels exist once per drone, each on that drone's own bus; in "
         "`run.lcmlog` they appear\nas `D<id>/<CHANNEL>`, world-bus channels as "
         "`WORLD/<CHANNEL>`.\nThe streams have ports of their own: the drone bus's port "
         "plus the offset shown\n(`udpm://239.255.76.67:7921?ttl=0` is drone 1's `DEPTH` with "
         "the default ports); their readers\nlisten on the bus's port too.\n\n"
      << "| channel | type | bus | rate | publisher | subscribers | logged | meaning |\n"
      << "|---|---|---|---|---|---|---|---|\n";
  for (const ChannelSpec& c : registry()) {
    out << "| `" << c.name << "` | `" << c.type << "` | "
        << (c.bus == BusKind::kDrone ? "drone" : "world")
        << (c.port_offset ? ", port + " + std::to_string(c.port_offset) : "") << " | " << c.rate << " | "
        << c.publisher << " | " << c.subscribers << " | " << (c.logged ? "yes" : "no") << " | "
        << c.meaning << " |\n";
  }
  return out.str();
}

}  // namespace mpcde::channels
