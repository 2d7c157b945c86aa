#include "mpcde/procman/deputy_config.hpp"

#include "mpcde/runtime/config.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <csignal>
#include <fstream>
#include <regex>

using mpcde::ConfigError;
using namespace mpcde::procman;

namespace {

const char* kFullConfig = R"(deputy: drone1
log_dir: logs/runs/2026-12-13T10-00-00/drone1
commands:
  - name: depth_mapper
    exec: build/bin/mpcde-depth-mapper
    args: ["--drone", "1"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0", LEVEL: 3}
    group: perception
    start_order: 10
    auto_start: false
    auto_respawn: false
    respawn_backoff: {initial_s: 0.25, max_s: 8, factor: 3}
    stop_signal: SIGTERM
    stop_grace_s: 1.5
    liveness: {channel: STATUS_DEPTH_MAPPER, timeout_s: 4}
  - name: tracker
    exec: build/bin/mpcde-tracker
)";

// The ConfigError message of parsing TEXT (named d.yaml), or "" if it parses.
std::string error_of(const std::string& text) {
  try {
    parse_deputy_config(text, "d.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

const std::string kHeader = "deputy: d\ncommands:\n  - name: a\n    exec: /bin/true\n";  // 4 lines

}  // namespace

TEST(procman_config, ParsesEveryKey) {
  const DeputyConfig config = parse_deputy_config(kFullConfig, "d.yaml");
  EXPECT_EQ(config.deputy, "drone1");
  EXPECT_EQ(config.log_dir, "logs/runs/2026-12-13T10-00-00/drone1");
  ASSERT_EQ(config.commands.size(), 2u);
  const CommandSpec& mapper = config.commands[0];
  EXPECT_EQ(mapper.name, "depth_mapper");
  EXPECT_EQ(mapper.exec, "build/bin/mpcde-depth-mapper");
  EXPECT_EQ(mapper.args, (std::vector<std::string>{"--drone", "1"}));
  EXPECT_EQ(mapper.env.at("LCM_DEFAULT_URL"), "udpm://239.255.76.67:7671?ttl=0");
  EXPECT_EQ(mapper.env.at("LEVEL"), "3");
  EXPECT_EQ(mapper.group, "perception");
  EXPECT_EQ(mapper.start_order, 10);
  EXPECT_FALSE(mapper.auto_start);
  EXPECT_FALSE(mapper.auto_respawn);
  EXPECT_DOUBLE_EQ(mapper.respawn_backoff.initial_s, 0.25);
  EXPECT_DOUBLE_EQ(mapper.respawn_backoff.max_s, 8.0);
  EXPECT_DOUBLE_EQ(mapper.respawn_backoff.factor, 3.0);
  EXPECT_EQ(mapper.stop_signal, SIGTERM);
  EXPECT_DOUBLE_EQ(mapper.stop_grace_s, 1.5);
  EXPECT_EQ(mapper.liveness_channel, "STATUS_DEPTH_MAPPER");
  EXPECT_DOUBLE_EQ(mapper.liveness_timeout_s, 4.0);
  EXPECT_EQ(config.commands[1].liveness_channel, "") << "no liveness rule unless given";
}

TEST(procman_config, AppliesDefaults) {
  const DeputyConfig config = parse_deputy_config(kFullConfig, "d.yaml");
  const CommandSpec& tracker = config.commands[1];
  EXPECT_TRUE(tracker.args.empty());
  EXPECT_TRUE(tracker.env.empty());
  EXPECT_EQ(tracker.group, "");
  EXPECT_EQ(tracker.start_order, 0);
  EXPECT_TRUE(tracker.auto_start);
  EXPECT_TRUE(tracker.auto_respawn);
  EXPECT_DOUBLE_EQ(tracker.respawn_backoff.initial_s, 0.5);
  EXPECT_DOUBLE_EQ(tracker.respawn_backoff.max_s, 30.0);
  EXPECT_DOUBLE_EQ(tracker.respawn_backoff.factor, 2.0);
  EXPECT_EQ(tracker.stop_signal, SIGINT);
  EXPECT_DOUBLE_EQ(tracker.stop_grace_s, 3.0);
  EXPECT_EQ(parse_deputy_config(kHeader, "d.yaml").log_dir, std::nullopt);
  EXPECT_EQ(parse_deputy_config(kHeader, "d.yaml").default_log_dir(), "logs/d");
}

TEST(procman_config, LoadsAFileAndNamesItInErrors) {
  const std::string path = testing::TempDir() + "procman_config_test_" + std::to_string(getpid()) + ".yaml";
  std::ofstream(path) << kHeader << "    auto_strat: true\n";
  try {
    load_deputy_config(path);
    FAIL() << "accepted an unknown key";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":5: key 'commands[0].auto_strat': unknown key");
  }
  std::ofstream(path) << kHeader;
  EXPECT_EQ(load_deputy_config(path).commands.at(0).exec, "/bin/true");
  std::remove(path.c_str());
}

TEST(procman_config, MissingFile) {
  try {
    load_deputy_config("/nonexistent/deputy.yaml");
    FAIL() << "loaded a missing file";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/deputy.yaml: cannot open the file");
  }
}

TEST(procman_config, UnknownKeysAnywhere) {
  EXPECT_EQ(error_of(kHeader + "logdir: x\n"), "d.yaml:5: key 'logdir': unknown key");
  EXPECT_EQ(error_of(kHeader + "    respawn_backoff: {initial_s: 1, inital: 2}\n"),
            "d.yaml:5: key 'commands[0].respawn_backoff.inital': unknown key");
}

TEST(procman_config, WrongTypes) {
  EXPECT_EQ(error_of(kHeader + "    start_order: first\n"),
            "d.yaml:5: key 'commands[0].start_order': expected an integer");
  EXPECT_EQ(error_of(kHeader + "    args: --fast\n"), "d.yaml:5: key 'commands[0].args': expected a list of strings");
  EXPECT_EQ(error_of(kHeader + "    auto_respawn: sometimes\n"),
            "d.yaml:5: key 'commands[0].auto_respawn': expected true or false");
  EXPECT_EQ(error_of(kHeader + "    env: [A, B]\n"), "d.yaml:5: key 'commands[0].env': expected a mapping of keys");
  EXPECT_EQ(error_of("deputy: d\ncommands: {a: 1}\n"), "d.yaml:2: key 'commands': expected a list");
}

TEST(procman_config, RequiredKeys) {
  EXPECT_EQ(error_of("commands: []\n"), "d.yaml:1: key 'deputy': missing (required)");
  EXPECT_EQ(error_of("deputy: d\n"), "d.yaml:1: key 'commands': missing (required)");
  EXPECT_EQ(error_of("deputy: d\ncommands:\n  - name: a\n"), "d.yaml:3: key 'commands[0].exec': missing (required)");
}

TEST(procman_config, RejectsDuplicateNamesAndEmptyExec) {
  EXPECT_EQ(error_of(kHeader + "  - name: a\n    exec: /bin/false\n"),
            "d.yaml:5: key 'commands[1].name': duplicate command name 'a' (first given at line 3)");
  EXPECT_EQ(error_of("deputy: d\ncommands:\n  - name: a\n    exec: \"\"\n"),
            "d.yaml:4: key 'commands[0].exec': must not be empty");
}

TEST(procman_config, RejectsBadNamesAndValues) {
  EXPECT_EQ(error_of("deputy: d\ncommands:\n  - name: ../a\n    exec: x\n"),
            "d.yaml:3: key 'commands[0].name': '../a' must be non-empty and use only letters, digits, '_', '-', '.'");
  EXPECT_EQ(error_of("deputy: d\ncommands:\n  - name: all\n    exec: x\n"),
            "d.yaml:3: key 'commands[0].name': 'all' is reserved: it means every command");
  EXPECT_EQ(error_of(kHeader + "    group: all\n"),
            "d.yaml:5: key 'commands[0].group': 'all' is reserved: it means every command");
  EXPECT_EQ(error_of(kHeader + "    stop_signal: SIGUSR1\n"),
            "d.yaml:5: key 'commands[0].stop_signal': expected one of SIGINT, SIGTERM, SIGKILL, SIGHUP");
  EXPECT_EQ(error_of(kHeader + "    stop_grace_s: -1\n"), "d.yaml:5: key 'commands[0].stop_grace_s': must not be negative");
  EXPECT_EQ(error_of(kHeader + "    respawn_backoff: {initial_s: 2, max_s: 1}\n"),
            "d.yaml:5: key 'commands[0].respawn_backoff.max_s': must be at least initial_s");
  EXPECT_EQ(error_of(kHeader + "    respawn_backoff: {factor: 0.5}\n"),
            "d.yaml:5: key 'commands[0].respawn_backoff.factor': must be at least 1");
  EXPECT_EQ(error_of(kHeader + "    liveness: {channel: STATUS_A, timeout_s: 0}\n"),
            "d.yaml:5: key 'commands[0].liveness.timeout_s': must be greater than 0");
  EXPECT_EQ(error_of(kHeader + "    liveness: {channel: STATUS_A}\n"),
            "d.yaml:5: key 'commands[0].liveness.timeout_s': missing (required)");
}

TEST(procman_config, SignalNames) {
  EXPECT_EQ(stop_signal_from_name("SIGHUP"), SIGHUP);
  EXPECT_EQ(stop_signal_from_name("sigint"), std::nullopt);
  EXPECT_EQ(signal_name(SIGKILL), "SIGKILL");
}

// The onboard computer's config of docs/px4.md loads, and runs every module of a drone beside the
// PX4 bridge, each from the build.
TEST(DeputyConfig, ThePx4OnboardExampleLoads) {
  const mpcde::procman::DeputyConfig c = mpcde::procman::load_deputy_config(std::string(MPCDE_SOURCE_DIR) + "/docs/px4/onboard_drone1.yaml");
  std::vector<std::string> names;
  for (const auto& cmd : c.commands) {
    names.push_back(cmd.name);
    EXPECT_EQ(cmd.exec, "build/bin/mpcde-" + std::regex_replace(cmd.name, std::regex("_"), "-"));
  }
  EXPECT_EQ(names, (std::vector<std::string>{"px4_bridge", "depth_mapper", "detector", "tracker", "yaw_planner",
                                             "traj_optimizer", "flight_bridge"}));
}
