// A simulation scenario: the world, the drones and their missions, the vehicle, sensors and
// communication model. Loaded from YAML with errors that name the file, line, key and reason.
#pragma once

#include "mpcde/sim/camera.hpp"
#include "mpcde/sim/forest.hpp"
#include "mpcde/sim/world.hpp"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::sim {

struct DroneSpec {
  int id = 0;
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  double yaw = 0;  // rad
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double max_vel_mps = 1.0;  // this drone's speed limit, in its MISSION (default: vehicle.max_vel)
  // How its setpoints reach the vehicle: "direct" (SETPOINT to the simulator's controller) or
  // "mavlink" (through mpcde-px4-bridge to the simulator's MAVLink test vehicle, from the ground).
  std::string bridge = "direct";
  bool via_mavlink() const { return bridge == "mavlink"; }
};

struct VehicleSpec {
  double radius_m = 0.15;         // collision radius (the paper's 180 mm frame)
  double max_vel_mps = 1.0;       // mission speed limit of every drone without its own
  double max_acc_mps2 = 2.0;      // mission acceleration limit
  double max_yaw_rate_rad_s = 2.0;  // the body's (and camera's) yaw-rate limit, in the mission too
  double swarm_clearance_m = 0.7;   // C_s (Table II), in the mission: what every module keeps
};

struct CameraConfig {
  CameraSpec depth;               // geometry, range, noise (shared by the RGB camera)
  double depth_rate_hz = 15;
  double rgb_rate_hz = 25;        // 0 turns the RGB camera off
  int rgb_width = 320;
  int rgb_height = 240;
};

struct OdometrySpec {
  double rate_hz = 100;
  double position_noise_m = 0.005;   // white noise, standard deviation
  double velocity_noise_mps = 0.01;  // white noise, standard deviation
  double drift_mps = 0.0;            // random-walk bias growth, m per sqrt(s)
};

enum class CommModel { kDenied, kFov, kDelayed, kIdeal };

struct CommSpec {
  CommModel model = CommModel::kDenied;
  double delay_s = 0.5;   // delayed: always; fov: added to every delivery (0 unless set)
  double range_m = 5.0;   // fov: farthest delivery (defaults to the camera's range)
};

struct ForestConfig {
  ForestSpec spec;
  double keep_out_m = 1.0;  // clear radius around every start and goal
};

// A fault the simulator injects (issue 20), on the drones listed (every drone if none).
struct FaultSpec {
  enum class Kind { kDrop, kKill, kClockJump, kBlackout, kDelay, kDuplicate, kReorder, kCorrupt, kNan };
  Kind kind = Kind::kDrop;
  // kill: a module of the scenario's pilot; every other kind: a channel the simulator publishes on
  // a drone's bus (DEPTH, RGB, ODOMETRY, MISSION; nan: ODOMETRY or MISSION).
  std::string target;
  std::vector<int> drones;  // empty: every drone
  // drop, delay, duplicate, reorder, corrupt: the probability that it strikes each message
  double share = 0;
  double at_s = 0;          // kill, clock_jump, blackout, nan: when it strikes, s of simulated time
  double for_s = 0;         // kill: how long the module is dead before it is made afresh (0: for
                            // good); blackout: how long nothing arrives
  double offset_s = 0;      // clock_jump: added to the stamps, s
  int messages = 1;         // clock_jump, nan: how many messages carry it
  double delay_s = 0;       // delay: how much later a message arrives, s
  int bytes = 4;            // corrupt: bytes of a message overwritten at random

  bool applies_to(int drone_id) const;
  const char* kind_name() const;
  // Whether it acts on each message with its share (drop, delay, duplicate, reorder, corrupt).
  bool per_message() const;
};

struct Scenario {
  std::string source;       // file the scenario came from
  std::vector<std::string> overrides;  // the "dotted.key=VALUE" overrides applied to it
  std::string name;
  uint64_t seed = 1;
  double duration_s = 60;
  double goal_tolerance_m = 0.5;
  Bounds bounds;
  std::vector<Prism> obstacles;          // explicit ones, then the generated forest
  int forest_requested = 0;              // pillars asked of the generator
  int forest_placed = 0;                 // pillars it placed
  std::vector<DroneSpec> drones;
  VehicleSpec vehicle;
  CameraConfig camera;
  OdometrySpec odometry;
  CommSpec comm;
  std::string pilot = "mpcde";           // which modules fly each drone (drone_stack.cpp)
  std::map<std::string, double> latency_s;  // modelled compute latency per module
  std::map<std::string, std::string> module_params;  // module -> YAML mapping of its parameters
  double physics_hz = 500;
  bool log_images = false;  // DEPTH and RGB into run.lcmlog (large)
  bool log_maps = false;    // LOCAL_MAP into run.lcmlog (about 0.6 MB/s per drone)
  std::vector<FaultSpec> faults;
  // Whether run.lcmlog keeps CHANNEL: what the channel registry logs, and images and maps if
  // asked.
  bool logs(const std::string& channel) const;
  // Whether any drone flies through the PX4 bridge (bridge: mavlink).
  bool any_via_mavlink() const {
    for (const DroneSpec& d : drones) {
      if (d.via_mavlink()) return true;
    }
    return false;
  }
};

// Loads PATH, applies each "dotted.key=VALUE" override (VALUE in YAML), then SEED if given.
// Throws ConfigError naming the file, line, key and reason.
Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides = {},
                       std::optional<uint64_t> seed = std::nullopt);
Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name,
                        const std::vector<std::string>& overrides = {},
                        std::optional<uint64_t> seed = std::nullopt);

const char* comm_model_name(CommModel model);

}  // namespace mpcde::sim
