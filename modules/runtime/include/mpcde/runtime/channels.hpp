// The channel registry: every channel of mpcde in one table. Modules take channel names from
// here; docs/channels.md is generated from it (`mpcde channels`) and a test keeps them equal.
#pragma once

#include <string>
#include <vector>

namespace mpcde::channels {

// Drone bus: each drone's own; only its modules and the simulator are on it.
inline constexpr const char* kDepth = "DEPTH";
inline constexpr const char* kRgb = "RGB";
inline constexpr const char* kOdometry = "ODOMETRY";
inline constexpr const char* kMission = "MISSION";
inline constexpr const char* kLocalMap = "LOCAL_MAP";
inline constexpr const char* kDetections = "DETECTIONS";
inline constexpr const char* kTracks = "TRACKS";
inline constexpr const char* kYawPlan = "YAW_PLAN";
inline constexpr const char* kReplanRequest = "REPLAN_REQUEST";
inline constexpr const char* kTrajectory = "TRAJECTORY";
inline constexpr const char* kSetpoint = "SETPOINT";
inline constexpr const char* kSwarmTrajectoryOut = "SWARM_TRAJECTORY_OUT";
inline constexpr const char* kSwarmTrajectoryIn = "SWARM_TRAJECTORY_IN";
inline constexpr const char* kOffboardState = "OFFBOARD_STATE";
inline constexpr const char* kFlightCommand = "FLIGHT_COMMAND";
inline constexpr const char* kProcmanStatus = "PROCMAN_STATUS";
inline constexpr const char* kProcmanOrder = "PROCMAN_ORDER";
// Module status channels are "STATUS_" + the module's name in capitals.
inline constexpr const char* kStatusPrefix = "STATUS_";
// World bus: the simulator's truth; no drone module is on it.
inline constexpr const char* kWorldTruth = "WORLD_TRUTH";
inline constexpr const char* kWorldObstacles = "WORLD_OBSTACLES";

enum class BusKind { kDrone, kWorld };

struct ChannelSpec {
  std::string name;
  std::string type;          // lcm type in package mpcde
  BusKind bus;
  std::string rate;          // nominal rate
  std::string publisher;
  std::string subscribers;
  bool logged;               // recorded into run.lcmlog
  std::string meaning;
  // 0: on its bus's port. A stream (the images, the local map) travels on a port of its own, the
  // drone bus's plus this: a udpm socket is sent every message on its port, and each stream
  // outweighs the rest of the bus, so the processes that do not read it are spared it (Bus).
  int port_offset = 0;
};

// The status channel of the module named MODULE (lower case, as in the registry's columns).
std::string status_channel(const std::string& module);
// DEPTH and RGB: the camera images, kept out of logs and views unless asked for.
bool image_channel(const std::string& channel);

const std::vector<ChannelSpec>& registry();
// The registry's streams: the channels with a port of their own.
const std::vector<const ChannelSpec*>& streams();
const ChannelSpec* find(const std::string& name);
// The registry as the Markdown of docs/channels.md.
std::string registry_markdown();

}  // namespace mpcde::channels
