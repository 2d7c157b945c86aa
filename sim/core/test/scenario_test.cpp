#include "mpcde/runtime/config.hpp"
#include "mpcde/sim/scenario.hpp"

#include <gtest/gtest.h>

using namespace mpcde::sim;

namespace {

const char* kBase = R"(name: t
seed: 3
duration_s: 30
world:
  bounds: {min: [-10, -10, 0], max: [10, 10, 3]}
  obstacles:
    - {type: cylinder, center: [0, 0], radius: 0.5}
    - {type: box, center: [4, -2], size: [0.4, 3.0], yaw: 0.3}
drones:
  - {id: 1, start: [-5, 0, 1.2], goal: [5, 0, 1.2]}
  - {id: 2, start: [0, -5, 1.2], yaw: 1.57, goal: [0, 5, 1.2]}
)";

std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scenario(text, "s.yaml", overrides);
  } catch (const mpcde::ConfigError& e) {
    return e.what();
  }
  return "";
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  text.replace(text.find(from), from.size(), to);
  return text;
}

}  // namespace

TEST(Scenario, ParsesTheReferenceFormat) {
  const Scenario s = parse_scenario(kBase, "s.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 3u);
  ASSERT_EQ(s.drones.size(), 2u);
  EXPECT_DOUBLE_EQ(s.drones[1].yaw, 1.57);
  EXPECT_EQ(s.obstacles.size(), 2u);
  EXPECT_EQ(s.comm.model, CommModel::kDenied);
  EXPECT_DOUBLE_EQ(s.vehicle.radius_m, 0.15);
  EXPECT_EQ(s.camera.depth.width, 160);
}

TEST(Scenario, OverridesAndSeed) {
  const Scenario s = parse_scenario(kBase, "s.yaml", {"comm.model=delayed", "comm.delay_s=0.25",
                                                      "vehicle.max_vel=2.0"}, 42);
  EXPECT_EQ(s.comm.model, CommModel::kDelayed);
  EXPECT_DOUBLE_EQ(s.comm.delay_s, 0.25);
  EXPECT_DOUBLE_EQ(s.vehicle.max_vel_mps, 2.0);
  EXPECT_EQ(s.seed, 42u);
}

TEST(Scenario, PerDroneSpeedLimitDefaultsToTheVehicles) {
  const std::string text = replace(kBase, "goal: [0, 5, 1.2]}", "goal: [0, 5, 1.2], max_vel: 0.4}");
  const Scenario s = parse_scenario(text, "s.yaml", {"vehicle.max_vel=2.0"});
  EXPECT_DOUBLE_EQ(s.drones[0].max_vel_mps, 2.0);
  EXPECT_DOUBLE_EQ(s.drones[1].max_vel_mps, 0.4);
  EXPECT_EQ(error_of(replace(kBase, "goal: [0, 5, 1.2]}", "goal: [0, 5, 1.2], max_vel: 0}")),
            "s.yaml:11: key 'drones[1].max_vel': must be within [0.001, 100] (what a MISSION may "
            "carry)");
}

TEST(Scenario, TheMissionsLimitsAreWithinWhatAMissionMayCarry) {
  // Limits every module's mission check would refuse fail here, naming the key, rather than
  // leaving every drone without a mission it may fly.
  EXPECT_NE(error_of(kBase, {"vehicle.swarm_clearance=0.0005"}).find("vehicle.swarm_clearance"),
            std::string::npos);
  EXPECT_NE(error_of(kBase, {"vehicle.max_yaw_rate=150"}).find("vehicle.max_yaw_rate"),
            std::string::npos);
  EXPECT_NE(error_of(kBase, {"vehicle.max_vel=101"}).find("what a MISSION may carry"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kBase, "goal: [5, 0, 1.2]}", "goal: [5, 0, 1.2], max_vel: 0}")), "");
  const Scenario s = parse_scenario(kBase, "s.yaml", {"vehicle.swarm_clearance=0.9",
                                                      "vehicle.max_yaw_rate=1.5"});
  EXPECT_DOUBLE_EQ(s.vehicle.swarm_clearance_m, 0.9);
  EXPECT_DOUBLE_EQ(s.vehicle.max_yaw_rate_rad_s, 1.5);
}

TEST(Scenario, EachDroneFliesDirectOrThroughTheMavlinkBridge) {
  EXPECT_EQ(parse_scenario(kBase, "s.yaml").drones[0].bridge, "direct");
  const Scenario s = parse_scenario(replace(kBase, "goal: [0, 5, 1.2]}", "goal: [0, 5, 1.2], bridge: direct}"),
                                    "s.yaml", {"bridge=mavlink"});
  EXPECT_EQ(s.drones[0].bridge, "mavlink");
  EXPECT_EQ(s.drones[1].bridge, "direct");
  EXPECT_EQ(error_of(kBase, {"bridge=px4"}), "--set bridge=px4: key 'bridge': 'px4' is neither direct nor mavlink");
  // The bridge's parameters, for a scenario that flies one.
  EXPECT_EQ(parse_scenario(kBase, "s.yaml", {"bridge=mavlink", "modules.px4_bridge.takeoff_speed_mps=0.5"})
                .module_params.count("px4_bridge"),
            1u);
  EXPECT_NE(error_of(kBase, {"modules.px4_bridge.takeoff_speed_mps=0.5"}).find("no module 'px4_bridge'"),
            std::string::npos);
  EXPECT_NE(error_of(kBase, {"bridge=mavlink", "modules.px4_bridge.takeoff_speed_mps=9"}).find("takeoff_speed_mps"),
            std::string::npos);
  EXPECT_NE(error_of(std::string(kBase) + "faults: [{drop: ODOMETRY, share: 0.3}]\n", {"bridge=mavlink"}).find("its ODOMETRY comes from its bridge"),
            std::string::npos);
}

TEST(Scenario, UnknownKey) {
  EXPECT_EQ(error_of(replace(kBase, "duration_s: 30", "duration: 30")),
            "s.yaml:3: key 'duration': unknown key");
  EXPECT_EQ(error_of(kBase, {"camera.fov=90"}), "--set camera.fov=90: key 'camera.fov': unknown key");
}

TEST(Scenario, WrongType) {
  EXPECT_EQ(error_of(replace(kBase, "seed: 3", "seed: three")),
            "s.yaml:2: key 'seed': expected an integer");
  EXPECT_EQ(error_of(replace(kBase, "goal: [5, 0, 1.2]", "goal: [5, 0]")),
            "s.yaml:10: key 'drones[0].goal': expected a list of 3 numbers [x, y, z]");
}

TEST(Scenario, StartInsideAnObstacle) {
  EXPECT_EQ(error_of(replace(kBase, "start: [-5, 0, 1.2]", "start: [0.2, 0, 1.2]")),
            "s.yaml:10: key 'drones[0].start': [0.2, 0, 1.2] is inside obstacle 0 "
            "(clearance -0.300000 m < radius 0.150000 m)");
}

TEST(Scenario, GoalOutOfBounds) {
  EXPECT_EQ(error_of(replace(kBase, "goal: [0, 5, 1.2]", "goal: [0, 15, 1.2]")),
            "s.yaml:11: key 'drones[1].goal': [0, 15, 1.2] is outside world.bounds");
}

TEST(Scenario, DuplicateDroneId) {
  EXPECT_EQ(error_of(replace(kBase, "- {id: 2,", "- {id: 1,")),
            "s.yaml:11: key 'drones[1].id': duplicate drone id 1");
}

TEST(Scenario, BadEnumsAndValues) {
  EXPECT_EQ(error_of(kBase, {"comm.model=radio"}),
            "--set comm.model=radio: key 'comm.model': 'radio' is not one of: denied, fov, delayed, "
            "ideal");
  EXPECT_EQ(error_of(kBase, {"pilot=magic"}),
            "--set pilot=magic: key 'pilot': unknown pilot 'magic' (known: mpcde, scripted, sharing)");
  EXPECT_EQ(error_of(replace(kBase, "duration_s: 30", "duration_s: -1")),
            "s.yaml:3: key 'duration_s': must be a positive number");
}

TEST(Scenario, RandomForestKeepsStartsAndGoalsClear) {
  const std::string text = replace(kBase, "  obstacles:",
                                   "  random_forest: {count: 60, radius: [0.2, 0.3], min_gap: 0.8}\n"
                                   "  obstacles:");
  const Scenario a = parse_scenario(text, "s.yaml");
  const Scenario b = parse_scenario(text, "s.yaml");
  EXPECT_GT(a.obstacles.size(), 30u);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].center, b.obstacles[i].center) << "same seed, same world";
  }
  const World world(a.bounds, a.obstacles);
  for (const DroneSpec& d : a.drones) {
    EXPECT_GE(world.obstacle_distance(d.start), 0.99);
    EXPECT_GE(world.obstacle_distance(d.goal), 0.99);
  }
  const Scenario c = parse_scenario(text, "s.yaml", {}, 4);
  EXPECT_NE(c.obstacles.back().center, a.obstacles.back().center) << "another seed, another world";
}

TEST(Scenario, RandomForestLeavesItsClearBoxesFree) {
  const std::string text = replace(kBase, "  obstacles:",
                                   "  random_forest: {count: 80, radius: [0.2, 0.3], min_gap: 0.5,\n"
                                   "                  clear: [{min: [-10, -1], max: [10, 1]}]}\n"
                                   "  obstacles:");
  const Scenario s = parse_scenario(text, "s.yaml");
  ASSERT_GT(s.obstacles.size(), 30u);
  for (std::size_t i = 2; i < s.obstacles.size(); ++i) {  // the pillars, after the two explicit ones
    EXPECT_GE(std::abs(s.obstacles[i].center.y()) - s.obstacles[i].radius, 1.0 - 1e-9);
  }
  EXPECT_EQ(error_of(replace(text, "max: [10, 1]", "max: [10, -2]")),
            "s.yaml:7: key 'world.random_forest.clear[0]': max must be above min on both axes");
}

TEST(Scenario, CommittedScenariosLoad) {
  for (const char* name : {"default.yaml", "cross2.yaml", "single_open.yaml"}) {
    EXPECT_NO_THROW(load_scenario(std::string(MPCDE_SCENARIO_DIR) + "/" + name)) << name;
  }
}

TEST(Scenario, ModuleParametersAreCheckedAgainstThePilotsModules) {
  const Scenario s = parse_scenario(kBase, "s.yaml",
                                    {"pilot=mpcde", "modules.flight_bridge.brake_decel_mps2=3.0",
                                     "latency_s.traj_optimizer=0.02"});
  ASSERT_EQ(s.module_params.count("flight_bridge"), 1u);
  EXPECT_NE(s.module_params.at("flight_bridge").find("brake_decel_mps2: 3"), std::string::npos);
  EXPECT_DOUBLE_EQ(s.latency_s.at("traj_optimizer"), 0.02);
  EXPECT_EQ(error_of(kBase, {"pilot=mpcde", "modules.flight_bridge.brake=3.0"}),
            "--set modules.flight_bridge.brake=3.0: key 'modules.flight_bridge.brake': unknown "
            "parameter of flight_bridge");
  EXPECT_EQ(error_of(kBase, {"pilot=scripted", "latency_s.teleporter=0.1"}),
            "--set latency_s.teleporter=0.1: key 'latency_s.teleporter': no module 'teleporter' in "
            "pilot scripted (scripted_pilot)");
}

TEST(Scenario, FaultsParseAndBadOnesNameTheirKey) {
  const Scenario s = parse_scenario(kBase, "s.yaml",
                                    {"faults=[{drop: DEPTH, share: 0.3}, {kill: traj_optimizer, at_s: 4, "
                                     "for_s: 1, drones: [2]}, {clock_jump: ODOMETRY, at_s: 5, offset_s: 10}]"});
  ASSERT_EQ(s.faults.size(), 3u);
  EXPECT_EQ(s.faults[0].kind, FaultSpec::Kind::kDrop);
  EXPECT_DOUBLE_EQ(s.faults[0].share, 0.3);
  EXPECT_TRUE(s.faults[0].applies_to(1) && s.faults[0].applies_to(2));
  EXPECT_EQ(s.faults[1].target, "traj_optimizer");
  EXPECT_FALSE(s.faults[1].applies_to(1));
  EXPECT_TRUE(s.faults[1].applies_to(2));
  EXPECT_EQ(s.faults[2].messages, 1);
  EXPECT_DOUBLE_EQ(s.faults[2].offset_s, 10);
  const auto bad = [](const std::string& faults) { return error_of(kBase, {"faults=" + faults}); };
  EXPECT_NE(bad("[{drop: TRACKS, share: 0.1}]").find("key 'faults[0].drop': 'TRACKS' is not a channel the simulator publishes"),
            std::string::npos);
  EXPECT_NE(bad("[{drop: DEPTH, share: 1.5}]").find("key 'faults[0].share': must be in [0, 1]"), std::string::npos);
  EXPECT_NE(bad("[{kill: planner, at_s: 1}]").find("key 'faults[0].kill': no module 'planner' in pilot mpcde"),
            std::string::npos);
  EXPECT_NE(bad("[{kill: tracker, drones: [9]}]").find("key 'faults[0].drones': no drone 9"), std::string::npos);
  EXPECT_NE(bad("[{drop: DEPTH, kill: tracker}]").find("a fault is one of drop, kill, clock_jump, "
                                                        "blackout, delay, duplicate, reorder, corrupt or nan"),
            std::string::npos);
  EXPECT_NE(bad("[{nan: DEPTH, at_s: 1}]").find("key 'faults[0].nan': 'DEPTH': NaNs go into ODOMETRY or MISSION"),
            std::string::npos);
  EXPECT_NE(bad("[{blackout: RGB, at_s: 1}]").find("key 'faults[0].for_s'"), std::string::npos);
  EXPECT_NE(bad("[{delay: DEPTH, by_s: 0}]").find("key 'faults[0].by_s': must be positive"), std::string::npos);
  EXPECT_NE(bad("[{corrupt: RGB, bytes: 0}]").find("key 'faults[0].bytes': must be at least 1"), std::string::npos);
  EXPECT_NE(bad("[{duplicate: RGB, share: -0.5}]").find("key 'faults[0].share': must be in [0, 1]"),
            std::string::npos);
  EXPECT_NE(bad("[{reorder: ODOMETRY, at_s: 2}]").find("at_s"), std::string::npos) << "not timed";
  const Scenario more = parse_scenario(kBase, "s.yaml",
                                       {"faults=[{delay: DEPTH, by_s: 0.2}, {corrupt: RGB, share: 0.1}]"});
  EXPECT_DOUBLE_EQ(more.faults[0].share, 1.0) << "every message unless told";
  EXPECT_DOUBLE_EQ(more.faults[0].delay_s, 0.2);
  EXPECT_EQ(more.faults[1].bytes, 4);
  EXPECT_NE(bad("[{clock_jump: ODOMETRY, at_s: 1}]").find("offset_s"), std::string::npos);
  EXPECT_NE(bad("[{drop: DEPTH, share: 0.1, when: 3}]").find("when"), std::string::npos);
}
