#include "mpcde/sim/simulator.hpp"

#include "mpcde/detector/detector_module.hpp"
#include "mpcde/runtime/params.hpp"

#include "mpcde/mission_v3_t.hpp"
#include "mpcde/module_status_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/offboard_state_t.hpp"
#include "mpcde/world_truth_t.hpp"
#include "mpcde/shared_trajectory_t.hpp"
#include "mpcde/runtime/channels.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <vector>

using namespace mpcde;
using namespace mpcde::sim;

namespace {

std::string temp_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("mpcde_sim_test_" + name);
  std::filesystem::remove_all(dir);
  return dir.string();
}

Scenario small_scenario(const std::vector<std::string>& overrides = {}) {
  return parse_scenario(R"(name: small
pilot: scripted
seed: 5
duration_s: 4
world:
  bounds: {min: [-6, -6, 0], max: [6, 6, 3]}
  random_forest: {count: 8, radius: [0.2, 0.3], min_gap: 1.0, keep_out_m: 1.5}
drones:
  - {id: 1, start: [-4, 0, 1.2], goal: [4, 0, 1.2]}
  - {id: 2, start: [0, -4, 1.2], yaw: 1.57, goal: [0, 4, 1.2]}
camera: {width: 64, height: 48, rgb_width: 64, rgb_height: 48}
)", "small.yaml", overrides);
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json without_wall_clock(nlohmann::json r) {
  r.erase("wall_time_s");
  r.erase("real_time_factor");
  return r;
}

std::map<std::string, int> channel_counts(const std::string& log_path) {
  std::map<std::string, int> counts;
  lcm::LogFile log(log_path, "r");
  while (const lcm::LogEvent* e = log.readNextEvent()) ++counts[e->channel];
  return counts;
}

// Offers its own trajectory at every odometry message and counts what arrives from others.
class Broadcaster : public Module {
 public:
  explicit Broadcaster(ModuleContext c) : Module("broadcaster", c) {
    subscribe(channels::kOdometry, &Broadcaster::on_odometry);
  }

 private:
  void on_odometry(const odometry_t& odom) {
    shared_trajectory_t msg{};
    msg.utime = odom.utime;
    msg.sender_id = drone_id();
    msg.trajectory.utime = odom.utime;
    publish(channels::kSwarmTrajectoryOut, msg);
  }
};

}  // namespace

TEST(Simulator, SameScenarioAndSeedGiveIdenticalResultsAndLogs) {
  const std::string a = temp_dir("det_a"), b = temp_dir("det_b");
  RunOptions options;
  options.out_dir = a;
  const auto ra = Simulator(small_scenario({"pilot=mpcde"}), options).run();
  options.out_dir = b;
  const auto rb = Simulator(small_scenario({"pilot=mpcde"}), options).run();
  EXPECT_EQ(without_wall_clock(ra).dump(), without_wall_clock(rb).dump());
  EXPECT_EQ(file_bytes(a + "/run.lcmlog"), file_bytes(b + "/run.lcmlog"));
  EXPECT_GT(file_bytes(a + "/run.lcmlog").size(), 10000u);

  const auto counts = channel_counts(a + "/run.lcmlog");
  EXPECT_NEAR(counts.at("D1/ODOMETRY"), 400, 2);   // 100 Hz for 4 s
  EXPECT_NEAR(counts.at("D2/SETPOINT"), 200, 2);   // 50 Hz
  EXPECT_EQ(counts.at("D1/MISSION"), 4);
  EXPECT_GT(counts.at("WORLD/WORLD_TRUTH"), 190);
  EXPECT_EQ(counts.count("D1/DEPTH"), 0u) << "images are not logged unless log.images is set";
  EXPECT_NEAR(counts.at("D1/YAW_PLAN"), 40, 1);    // 10 Hz
  EXPECT_EQ(counts.count("D1/LOCAL_MAP"), 0u) << "maps are not logged unless log.maps is set";
  EXPECT_GE(counts.at("D2/TRAJECTORY"), 4);        // the first plan, then periodic replans
  EXPECT_GE(counts.at("D1/STATUS_FLIGHT_BRIDGE"), 3);
}

// The drones render and settle on a pool of threads: the flight, its log and its result must not
// depend on how many. Three MP-CDE drones on two threads share them unevenly, and under the ideal
// comm model each drone's offers reach the others' buses (the order across drones matters).
TEST(Simulator, TheThreadCountChangesNeitherTheLogNorTheResult) {
  const Scenario three = small_scenario(
      {"pilot=mpcde", "seed=9", "duration_s=3", "comm.model=ideal",
       "drones=[{id: 1, start: [-4, 0, 1.2], goal: [4, 0, 1.2]}, {id: 2, start: [0, -4, 1.2], yaw: 1.57, goal: [0, 4, 1.2]},"
       " {id: 3, start: [4, 1, 1.2], yaw: 3.14, goal: [-4, 1, 1.2]}]"});
  std::vector<std::string> logs, results, dirs;
  for (std::size_t threads : {1, 2, 3}) {
    RunOptions options;
    options.out_dir = temp_dir("threads_" + std::to_string(threads));
    options.threads = threads;
    options.extra_modules = [](Bus& bus, int id) {
      std::vector<std::unique_ptr<Module>> m;
      m.push_back(std::make_unique<Broadcaster>(ModuleContext{bus, id}));
      return m;
    };
    results.push_back(without_wall_clock(Simulator(three, options).run()).dump());
    logs.push_back(file_bytes(options.out_dir + "/run.lcmlog"));
    dirs.push_back(options.out_dir);
  }
  const auto counts = channel_counts(dirs[0] + "/run.lcmlog");
  ASSERT_GT(counts.at("D3/SWARM_TRAJECTORY_IN"), 100);
  ASSERT_GT(counts.at("D1/TRAJECTORY"), 2);
  for (std::size_t k = 1; k < logs.size(); ++k) {
    EXPECT_EQ(results[k], results[0]) << k + 1 << " threads";
    EXPECT_TRUE(logs[k] == logs[0]) << k + 1 << " threads: the log differs";
  }
}

TEST(Simulator, EachDronesMissionCarriesItsOwnSpeedLimitTheVehiclesOtherLimitsAndTheGeofence) {
  RunOptions options;
  options.out_dir = temp_dir("speed_limits");
  const Scenario scenario = parse_scenario(R"(name: two_speeds
pilot: scripted
duration_s: 4
world: {bounds: {min: [-6, -6, 0], max: [6, 6, 3]}}
drones:
  - {id: 1, start: [-4, -2, 1.2], goal: [4, -2, 1.2]}
  - {id: 2, start: [-4, 2, 1.2], goal: [4, 2, 1.2], max_vel: 0.5}
camera: {width: 64, height: 48, rgb_width: 64, rgb_height: 48}
vehicle: {max_acc: 1.5, max_yaw_rate: 1.25, swarm_clearance: 0.9}
)", "two_speeds.yaml");
  const auto r = Simulator(scenario, options).run();
  std::map<std::string, std::set<double>> limits;
  std::set<std::vector<double>> others;
  lcm::LogFile log(options.out_dir + "/run.lcmlog", "r");
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (e->channel != "D1/MISSION" && e->channel != "D2/MISSION") continue;
    mission_v3_t m;
    ASSERT_EQ(m.decode(e->data, 0, e->datalen), e->datalen);
    limits[e->channel].insert(m.max_velocity_mps);
    others.insert({m.max_acceleration_mps2, m.max_yaw_rate_rad_s, m.swarm_clearance_m});
    // The geofence is the world's bounds.
    others.insert({double(m.has_geofence), m.geofence_min[0], m.geofence_min[1], m.geofence_min[2],
                   m.geofence_max[0], m.geofence_max[1], m.geofence_max[2]});
  }
  EXPECT_EQ(others, (std::set<std::vector<double>>{{1.5, 1.25, 0.9}, {1, -6, -6, 0, 6, 6, 3}}));
  EXPECT_EQ(limits["D1/MISSION"], std::set<double>{1.0});
  EXPECT_EQ(limits["D2/MISSION"], std::set<double>{0.5});
  // The scripted pilot flies at its mission's limit: the slower drone covers about half the way.
  const double fast = r["drones"][0]["path_length_m"].get<double>();
  const double slow = r["drones"][1]["path_length_m"].get<double>();
  EXPECT_NEAR(slow / fast, 0.5, 0.1);
}

TEST(Simulator, ResultJsonHasTheDocumentedFields) {
  RunOptions options;
  options.out_dir = temp_dir("fields");
  Simulator(small_scenario(), options).run();
  std::ifstream in(options.out_dir + "/result.json");
  const auto r = nlohmann::json::parse(in);
  for (const char* key : {"success", "sim_time_s", "wall_time_s", "real_time_factor",
                          "min_interdrone_distance_m", "collisions", "drones"}) {
    EXPECT_TRUE(r.contains(key)) << key;
  }
  ASSERT_EQ(r["drones"].size(), 2u);
  for (const char* key : {"id", "reached_goal", "time_to_goal_s", "collided",
                          "min_obstacle_clearance_m", "path_length_m", "observed_area_m2"}) {
    EXPECT_TRUE(r["drones"][0].contains(key)) << key;
  }
  EXPECT_GT(r["drones"][0]["observed_area_m2"].get<double>(), 5.0);
  EXPECT_GT(r["drones"][0]["path_length_m"].get<double>(), 2.0);
}

// Every module's parameters as the run used them, readable back by the module's own ParamSet.
TEST(Simulator, TheRunFolderHoldsTheParametersEveryModuleRanWith) {
  RunOptions options;
  options.out_dir = temp_dir("params");
  Simulator(small_scenario({"pilot=mpcde", "duration_s=0.5", "modules.detector.score_threshold=0.625",
                            "modules.yaw_planner.enable_exploring=false"}),
            options)
      .run();
  std::ifstream in(options.out_dir + "/result.json");
  EXPECT_EQ(nlohmann::json::parse(in)["params"], "params.yaml");
  const YAML::Node params = YAML::LoadFile(options.out_dir + "/params.yaml");
  for (const char* module : {"depth_mapper", "detector", "tracker", "yaw_planner", "traj_optimizer", "flight_bridge"}) {
    EXPECT_TRUE(params[module].IsMap()) << module;
  }
  EXPECT_EQ(params["detector"]["score_threshold"].as<double>(), 0.625);
  EXPECT_EQ(params["detector"]["input_size"].as<int>(), 320) << "a default";
  EXPECT_EQ(params["detector"]["engine"].as<std::string>(), "portable");
  EXPECT_FALSE(params["yaw_planner"]["enable_exploring"].as<bool>());

  // The detector's section is a parameter file its process takes.
  detector::Params read;
  ParamSet set("detector");
  read.declare(set);
  YAML::Emitter section;
  section << params["detector"];
  set.load(ConfigNode::load_string(section.c_str(), "params.yaml"));
  EXPECT_EQ(read.score_threshold, 0.625);
}

TEST(Simulator, ScriptedPilotFliesToItsGoal) {
  RunOptions options;
  options.out_dir = temp_dir("single");
  const Scenario s =
      load_scenario(std::string(MPCDE_SCENARIO_DIR) + "/single_open.yaml", {"pilot=scripted"});
  const auto r = Simulator(s, options).run();
  EXPECT_TRUE(r["success"].get<bool>());
  const auto& d = r["drones"][0];
  EXPECT_TRUE(d["reached_goal"].get<bool>());
  // 10 m at 1 m/s with 2 m/s^2 ramps takes 10.5 s; arriving within 0.5 m is a little sooner.
  EXPECT_NEAR(d["time_to_goal_s"].get<double>(), 10.0, 0.5);
  EXPECT_NEAR(d["path_length_m"].get<double>(), 9.5, 0.3);
  EXPECT_LT(r["sim_time_s"].get<double>(), 11.0) << "the run ends once every drone is done";
}

TEST(Simulator, ADroneBehindThePx4BridgeTakesOffFromTheGroundAndArrives) {
  RunOptions options;
  options.out_dir = temp_dir("px4");
  const Scenario s = load_scenario(std::string(MPCDE_SCENARIO_DIR) + "/single_open.yaml",
                                   {"pilot=scripted", "bridge=mavlink", "modules.px4_bridge.takeoff_speed_mps=0.8"});
  const auto r = Simulator(s, options).run();
  EXPECT_TRUE(r["success"].get<bool>()) << r.dump(2);
  // The bridge ran with the scenario's parameter, and params.yaml says so.
  const std::string params = file_bytes(options.out_dir + "/params.yaml");
  EXPECT_NE(params.find("px4_bridge:\n"), std::string::npos) << params;
  EXPECT_NE(params.find("takeoff_speed_mps: 0.8"), std::string::npos) << params;
  // The climb from the ground (centre 0.25 m up) to 1.2 m comes before the 10 m.
  EXPECT_GT(r["drones"][0]["path_length_m"].get<double>(), 10.2);
  EXPECT_TRUE(r["problems"].empty()) << r["problems"].dump();
  // The bridge's flight, in the log: its state machine and the vehicle's estimate on the bus.
  std::vector<std::string> states;
  double first_height = -1;
  lcm::LogFile log(options.out_dir + "/run.lcmlog", "r");
  int odometry = 0;
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const std::string channel = e->channel;
    if (channel == "D1/OFFBOARD_STATE") {
      offboard_state_t m;
      ASSERT_GE(m.decode(e->data, 0, e->datalen), 0);
      if (states.empty() || states.back() != m.state) states.push_back(m.state);
    } else if (channel == "D1/ODOMETRY") {
      ++odometry;
    } else if (channel == "WORLD/WORLD_TRUTH" && first_height < 0) {
      world_truth_t m;
      ASSERT_GE(m.decode(e->data, 0, e->datalen), 0);
      first_height = m.drones[0].pose.position[2];
    }
  }
  EXPECT_EQ(states, (std::vector<std::string>{"wait_vehicle", "standby", "request_offboard", "arming", "takeoff", "fly"}));
  EXPECT_NEAR(first_height, 0.25, 1e-9);
  EXPECT_GT(odometry, 900);  // 100 Hz from the bridge
}

TEST(Simulator, MpcdePipelineCrossesAForestAlone) {
  RunOptions options;
  options.out_dir = temp_dir("forest");
  const Scenario s = parse_scenario(R"(name: forest1
seed: 3
duration_s: 25
world:
  bounds: {min: [-8, -5, 0], max: [8, 5, 3]}
  random_forest: {preset: medium, region: {min: [-5, -5], max: [5, 5]}}
drones:
  - {id: 1, start: [-6.5, 0, 1.2], goal: [6.5, 0, 1.2]}
camera: {rgb_rate_hz: 0}
)", "forest1.yaml");
  ASSERT_GT(s.obstacles.size(), 5u);
  const auto r = Simulator(s, options).run();
  EXPECT_TRUE(r["success"].get<bool>()) << r.dump(2);
  EXPECT_GT(r["drones"][0]["min_obstacle_clearance_m"].get<double>(), 0.1);
}

TEST(Simulator, HeadOnDronesCollideAndTheResultSaysSo) {
  RunOptions options;
  options.out_dir = temp_dir("head_on");
  const Scenario s = parse_scenario(R"(name: head_on
pilot: scripted
duration_s: 15
world: {bounds: {min: [-6, -3, 0], max: [6, 3, 3]}}
drones:
  - {id: 1, start: [-4, 0, 1.2], goal: [4, 0, 1.2]}
  - {id: 2, start: [4, 0, 1.2], yaw: 3.14159, goal: [-4, 0, 1.2]}
)", "head_on.yaml");
  const auto r = Simulator(s, options).run();
  EXPECT_FALSE(r["success"].get<bool>());
  ASSERT_EQ(r["collisions"].size(), 1u);
  EXPECT_EQ(r["collisions"][0]["kind"], "drone");
  // Each flies 3.85 m: a 0.5 s ramp, then 1 m/s, plus the controller's lag.
  EXPECT_NEAR(r["collisions"][0]["time_s"].get<double>(), 4.2, 0.4);
  EXPECT_LT(r["min_interdrone_distance_m"].get<double>(), 0.3);
}

TEST(Simulator, DeniedModelBridgesNothingBetweenBuses) {
  auto run_with = [](const std::string& model) {
    RunOptions options;
    options.out_dir = temp_dir("comm_" + model);
    options.extra_modules = [](Bus& bus, int id) {
      std::vector<std::unique_ptr<Module>> m;
      m.push_back(std::make_unique<Broadcaster>(ModuleContext{bus, id}));
      return m;
    };
    Simulator(small_scenario({"comm.model=" + model, "duration_s=1"}), options).run();
    return channel_counts(options.out_dir + "/run.lcmlog");
  };
  const auto denied = run_with("denied");
  EXPECT_GT(denied.at("D1/SWARM_TRAJECTORY_OUT"), 90);
  EXPECT_EQ(denied.count("D1/SWARM_TRAJECTORY_IN"), 0u);
  EXPECT_EQ(denied.count("D2/SWARM_TRAJECTORY_IN"), 0u);
  const auto ideal = run_with("ideal");
  EXPECT_EQ(ideal.at("D2/SWARM_TRAJECTORY_IN"), ideal.at("D1/SWARM_TRAJECTORY_OUT"));
}

TEST(Simulator, InjectsTheScenariosFaultsAndReportsThem) {
  RunOptions options;
  options.out_dir = temp_dir("faults");
  const auto r = Simulator(small_scenario({"pilot=mpcde",
                                           "faults=[{drop: ODOMETRY, share: 0.3, drones: [1]},"
                                           " {clock_jump: ODOMETRY, at_s: 2, offset_s: 10, drones: [2]},"
                                           " {kill: traj_optimizer, at_s: 1, for_s: 1.5, drones: [2]}]"}),
                           options)
                     .run();
  int odometry_1 = 0, odometry_2 = 0, jumped = 0;
  std::vector<double> status_times;
  int64_t bridge_rejected = 0;
  lcm::LogFile log(options.out_dir + "/run.lcmlog", "r");
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const std::string channel = e->channel;
    if (channel == "D1/ODOMETRY") ++odometry_1;
    if (channel == "D2/ODOMETRY") {
      ++odometry_2;
      odometry_t o;
      ASSERT_GT(o.decode(e->data, 0, e->datalen), 0);
      if (o.utime > e->timestamp + 9000000) {
        ++jumped;
        EXPECT_NEAR(e->timestamp * 1e-6, 2.0, 0.02);
      }
    }
    if (channel == "D2/STATUS_TRAJ_OPTIMIZER") status_times.push_back(e->timestamp * 1e-6);
    if (channel == "D2/STATUS_FLIGHT_BRIDGE") {
      module_status_t status;
      ASSERT_GT(status.decode(e->data, 0, e->datalen), 0);
      bridge_rejected = status.messages_rejected;
    }
  }
  // 30 % of drone 1's 400 odometry messages lost (binomial sd 9), none of drone 2's.
  EXPECT_NEAR(odometry_1, 280, 30);
  EXPECT_NEAR(odometry_2, 400, 2);
  EXPECT_EQ(jumped, 1) << "one message 10 s ahead";
  EXPECT_GE(bridge_rejected, 1) << "the flight bridge refused the glitch";
  // Drone 2's optimiser says nothing while dead, from 1 s to 2.5 s, and speaks when made afresh.
  for (double t : status_times) EXPECT_TRUE(t < 1.0 + 1e-9 || t >= 2.5 - 1e-9) << t;
  EXPECT_TRUE(std::any_of(status_times.begin(), status_times.end(), [](double t) { return t >= 2.5; }));
  const auto& faults = r["faults"];
  ASSERT_EQ(faults.size(), 3u);
  EXPECT_EQ(faults[0]["kind"], "drop");
  EXPECT_EQ(faults[0]["dropped"].get<int>(), 400 - odometry_1);
  EXPECT_EQ(faults[0]["messages"].get<int>(), 400);
  EXPECT_EQ(faults[1]["kind"], "clock_jump");
  ASSERT_EQ(faults[2]["events"].size(), 1u);
  EXPECT_EQ(faults[2]["events"][0]["drone"], 2);
  EXPECT_NEAR(faults[2]["events"][0]["killed_at_s"].get<double>(), 1.0, 0.01);
  EXPECT_NEAR(faults[2]["events"][0]["respawned_at_s"].get<double>(), 2.5, 0.01);
  // The respawn is the run's one restart.
  ASSERT_EQ(r["restarts"].size(), 1u);
  EXPECT_EQ(r["restarts"][0]["drone"], 2);
  EXPECT_EQ(r["restarts"][0]["module"], "traj_optimizer");
  EXPECT_NEAR(r["restarts"][0]["at_s"].get<double>(), 2.5, 0.01);
  EXPECT_EQ(r["restarts"][0]["cause"], "respawned after a kill fault");
}

TEST(Simulator, InjectsTheMessageFaultsOnTheWayToTheBus) {
  // Each message fault on the scripted pilots' inputs, seen in the log (which records what reached
  // each bus, when it did) and in result.json.
  RunOptions options;
  options.out_dir = temp_dir("message_faults");
  const auto r = Simulator(small_scenario({"faults=[{duplicate: ODOMETRY, drones: [1]},"
                                           " {blackout: ODOMETRY, at_s: 2, for_s: 0.5, drones: [1]},"
                                           " {nan: ODOMETRY, at_s: 1, messages: 3, drones: [1]},"
                                           " {delay: MISSION, by_s: 0.25, drones: [2]},"
                                           " {reorder: MISSION, drones: [1]},"
                                           " {corrupt: ODOMETRY, share: 0.5, bytes: 8, drones: [2]}]"}),
                           options)
                     .run();
  int odometry_1 = 0, in_blackout = 0, with_nan = 0, undecodable_2 = 0;
  std::vector<int64_t> mission_1_stamps;
  std::vector<double> mission_2_times;
  lcm::LogFile log(options.out_dir + "/run.lcmlog", "r");
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    const std::string channel = e->channel;
    const double t = e->timestamp * 1e-6;
    if (channel == "D1/ODOMETRY") {
      ++odometry_1;
      in_blackout += t >= 2.0 && t < 2.5 - 1e-9;
      odometry_t o;
      ASSERT_GT(o.decode(e->data, 0, e->datalen), 0);
      if (std::isnan(o.pose.position[0])) {
        ++with_nan;
        EXPECT_GE(t, 1.0);
      }
    }
    if (channel == "D2/ODOMETRY") {
      odometry_t o;
      undecodable_2 += o.decode(e->data, 0, e->datalen) < 0;
    }
    if (channel == "D1/MISSION") {
      mission_v3_t m;
      ASSERT_GT(m.decode(e->data, 0, e->datalen), 0);
      mission_1_stamps.push_back(m.utime);
    }
    if (channel == "D2/MISSION") mission_2_times.push_back(t);
  }
  // 400 odometry messages in 4 s, each twice, but none in the blackout's 0.5 s (50 messages).
  EXPECT_NEAR(odometry_1, 2 * (400 - 50), 4);
  EXPECT_EQ(in_blackout, 0);
  EXPECT_EQ(with_nan, 2 * 3) << "three poisoned messages, duplicated";
  // Corrupted bytes anywhere: most fail to decode (fingerprint, sizes), some decode to nonsense.
  EXPECT_GT(undecodable_2, 20);
  // Missions at 0, 1, 2, 3 s: drone 2's arrive 0.25 s late; drone 1's in pairs, swapped.
  ASSERT_EQ(mission_2_times.size(), 4u);
  EXPECT_NEAR(mission_2_times[0], 0.25, 0.01);
  ASSERT_GE(mission_1_stamps.size(), 2u);
  EXPECT_GT(mission_1_stamps[0], mission_1_stamps[1]) << "the first mission came after the second";
  const auto& faults = r["faults"];
  ASSERT_EQ(faults.size(), 6u);
  EXPECT_EQ(faults[0]["kind"], "duplicate");
  EXPECT_EQ(faults[0]["struck"], faults[0]["messages"]);
  EXPECT_EQ(faults[1]["kind"], "blackout");
  EXPECT_EQ(faults[2]["kind"], "nan");
  EXPECT_EQ(faults[3]["by_s"], 0.25);
  EXPECT_EQ(faults[5]["kind"], "corrupt");
  EXPECT_NEAR(faults[5]["struck"].get<double>() / faults[5]["messages"].get<double>(), 0.5, 0.1);
}

TEST(Simulator, AModuleWhoseInputsClockWentBackIsMadeAfresh) {
  // From 2 s on, drone 1's odometry and missions are stamped 1.5 s back: a restarted clock. The
  // scripted pilot refuses them until it is confirmed, then asks to start afresh, and the
  // simulator makes it anew, as module_main does for a process: its status counts start again.
  RunOptions options;
  options.out_dir = temp_dir("clock_reset");
  const auto r = Simulator(small_scenario({"faults=[{clock_jump: ODOMETRY, at_s: 2, offset_s: -1.5, "
                                           "messages: 1000, drones: [1]}, {clock_jump: MISSION, "
                                           "at_s: 2, offset_s: -1.5, messages: 1000, drones: [1]}]"}),
                           options)
                     .run();
  std::vector<int64_t> received;
  lcm::LogFile log(options.out_dir + "/run.lcmlog", "r");
  while (const lcm::LogEvent* e = log.readNextEvent()) {
    if (std::string(e->channel) != "D1/STATUS_SCRIPTED_PILOT") continue;
    module_status_t status;
    ASSERT_GT(status.decode(e->data, 0, e->datalen), 0);
    received.push_back(status.messages_received);
  }
  ASSERT_GE(received.size(), 2u);
  bool fresh = false;
  for (std::size_t i = 1; i < received.size(); ++i) fresh |= received[i] < received[i - 1];
  EXPECT_TRUE(fresh) << "no status of a fresh module after the clock went back";
  ASSERT_EQ(r["restarts"].size(), 1u);
  EXPECT_EQ(r["restarts"][0]["module"], "scripted_pilot");
  EXPECT_GT(r["restarts"][0]["at_s"].get<double>(), 2.0);
  EXPECT_EQ(r["restarts"][0]["cause"], "the inputs' clock was reset");
}
