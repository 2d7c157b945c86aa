// The `mpcde` command's contract: exit 2 with a precise message on bad input, 0 on a completed run.
#include "mpcde_test_command.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace {

using Outcome = mpcde::testing::CommandOutcome;

Outcome run(const std::string& args) {
  return mpcde::testing::run_command(std::string(MPCDE_BIN) + " " + args);
}

std::string write_scenario(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path.string();
}

}  // namespace

TEST(MpcdeCli, BadScenarioExitsTwoNamingFileLineAndKey) {
  const std::string path = write_scenario("mpcde_bad.yaml", R"(name: bad
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 3]}
drones:
  - {id: 1, start: [0, 0, 1], goal: [9, 0, 1]}
)");
  const Outcome o = run("run " + path + " --out /tmp/mpcde_bad_out");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find(path + ":5: key 'drones[0].goal': [9, 0, 1] is outside world.bounds"),
            std::string::npos)
      << o.output;
  EXPECT_FALSE(std::filesystem::exists("/tmp/mpcde_bad_out/result.json")) << "nothing started";
}

TEST(MpcdeCli, MissingFileAndBadOverrideExitTwo) {
  Outcome o = run("run /nonexistent.yaml");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find("/nonexistent.yaml: cannot open the file"), std::string::npos);
  o = run(std::string("run ") + MPCDE_SCENARIO_DIR + "/single_open.yaml --set vehicle.max_vel=fast");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find("key 'vehicle.max_vel': expected a number"), std::string::npos) << o.output;
}

TEST(MpcdeCli, CompletedRunExitsZeroAndPrintsTheSummary) {
  const Outcome o = run(std::string("run ") + MPCDE_SCENARIO_DIR +
                        "/single_open.yaml --out /tmp/mpcde_cli_ok --set duration_s=2");
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("FAILURE"), std::string::npos) << "2 s is too short to arrive";
  EXPECT_NE(o.output.find("/tmp/mpcde_cli_ok/result.json"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists("/tmp/mpcde_cli_ok/run.lcmlog"));
}

TEST(MpcdeCli, LiveModeRunsModulesUnderProcmanOnUdpmBuses) {
  const Outcome o = run(std::string("run ") + MPCDE_SCENARIO_DIR +
                        "/single_open.yaml --realtime --base-port 7760 --out /tmp/mpcde_live"
                        " --set duration_s=3 --set pilot=scripted");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::ifstream in("/tmp/mpcde_live/result.json");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"mode\": \"live\""), std::string::npos);
  // The launcher names its run folder in the log line "logs in <dir>".
  const auto pos = o.output.find("logs in ");
  ASSERT_NE(pos, std::string::npos) << o.output;
  const std::string dir = o.output.substr(pos + 8, o.output.find(';', pos) - pos - 8);
  EXPECT_GT(std::filesystem::file_size(dir + "/drone1.lcmlog"), 1000u) << "lcm-logger per bus";
  EXPECT_GT(std::filesystem::file_size(dir + "/world.lcmlog"), 1000u);
  std::ifstream pilot_log(dir + "/drone1/scripted_pilot.log");
  std::stringstream pilot;
  pilot << pilot_log.rdbuf();
  EXPECT_NE(pilot.str().find("running on udpm://239.255.76.67:7761?ttl=0"), std::string::npos)
      << pilot.str();
}

TEST(MpcdeCli, BatchRunsEverySeedOfEveryVariantAndResumes) {
  const std::string suite = write_scenario("mpcde_suite.yaml", std::string(R"(name: tiny
scenario: )") + MPCDE_SCENARIO_DIR + R"(/single_open.yaml
seeds: {first: 1, count: 2}
variants:
  - {name: slow, set: [duration_s=1.5, vehicle.max_vel=0.5, pilot=scripted]}
  - {name: fast, set: [duration_s=1.5, "vehicle.max_vel=2.0", pilot=scripted]}
)");
  std::filesystem::remove_all("/tmp/mpcde_batch");
  Outcome o = run("batch " + suite + " --cores 2 --out /tmp/mpcde_batch");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("4 runs, 0 done before, 4 to run"), std::string::npos) << o.output;
  std::ifstream table("/tmp/mpcde_batch/table.csv");
  std::string header, slow, fast;
  std::getline(table, header);
  std::getline(table, slow);
  std::getline(table, fast);
  EXPECT_EQ(slow.rfind("slow,2,0.000,0.000,0,0,", 0), 0u) << slow;
  EXPECT_EQ(fast.rfind("fast,2,0.000,0.000,0,0,", 0), 0u) << fast;
  EXPECT_TRUE(std::filesystem::exists("/tmp/mpcde_batch/runs/fast/seed2/result.json"));

  std::filesystem::remove_all("/tmp/mpcde_batch/runs/slow/seed1");
  o = run("batch " + suite + " --cores 2 --out /tmp/mpcde_batch");
  EXPECT_NE(o.output.find("4 runs, 3 done before, 1 to run"), std::string::npos) << o.output;

  // --variant runs only the matching variants' missing seeds.
  std::filesystem::remove_all("/tmp/mpcde_batch/runs/slow/seed2");
  std::filesystem::remove_all("/tmp/mpcde_batch/runs/fast/seed2");
  o = run("batch " + suite + " --cores 2 --out /tmp/mpcde_batch --variant 'f*'");
  EXPECT_NE(o.output.find("4 runs, 2 done before, 1 to run"), std::string::npos) << o.output;
  EXPECT_FALSE(std::filesystem::exists("/tmp/mpcde_batch/runs/slow/seed2/result.json"));
  EXPECT_TRUE(std::filesystem::exists("/tmp/mpcde_batch/runs/fast/seed2/result.json"));
}

TEST(MpcdeCli, BadSuiteExitsTwo) {
  const std::string suite = write_scenario("mpcde_bad_suite.yaml", R"(name: bad
scenario: nowhere.yaml
seeds: {first: 1, count: 2}
variants: [{name: a}]
)");
  const Outcome o = run("batch " + suite);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find(":2: key 'scenario': no such file: /tmp/nowhere.yaml"), std::string::npos)
      << o.output;
}
