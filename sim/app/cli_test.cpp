// The `mpcde` command's contract: exit 2 with a precise message on bad input, 0 on a completed run.
#include "mpcde/detection_list_t.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/world_truth_t.hpp"

#include "mpcde/test_support/command.hpp"
#include "mpcde/test_support/log.hpp"
#include "mpcde/test_support/oldest_cpu.hpp"

#include <gtest/gtest.h>
#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>
#include <vector>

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

// A suite of two scripted variants, "slow" and "fast", flying DURATION_S each over seeds 1 to SEEDS.
std::string write_tiny_suite(const std::string& name, int seeds, double duration_s) {
  std::ostringstream text;
  text << "name: tiny\nscenario: " << MPCDE_SCENARIO_DIR << "/single_open.yaml\n"
       << "seeds: {first: 1, count: " << seeds << "}\nvariants:\n"
       << "  - {name: slow, set: [duration_s=" << duration_s << ", vehicle.max_vel=0.5, pilot=scripted]}\n"
       << "  - {name: fast, set: [duration_s=" << duration_s << ", vehicle.max_vel=2.0, pilot=scripted]}\n";
  return write_scenario(name, text.str());
}

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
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

  // A quiet console: the modules' warnings go to run.log, the summary counts them.
  EXPECT_EQ(o.output.find("[warning]"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("real-time factor"), std::string::npos) << "the progress line: " << o.output;
  const std::string log = file_bytes("/tmp/mpcde_cli_ok/run.log");
  EXPECT_NE(log.find("[drone 1 traj_optimizer] warning: plan braking"), std::string::npos) << log;
  EXPECT_TRUE(std::regex_search(o.output, std::regex(R"(counted \(their text: /tmp/mpcde_cli_ok/run.log\):\n +\d+  )")))
      << o.output;
  EXPECT_TRUE(std::regex_search(o.output, std::regex(R"(\n +\d+  traj_optimizer +plan braking\n)"))) << o.output;

  // --mcap: the log as MCAP beside it (its reading is the mcap.reference_reader test's).
  const Outcome with_mcap = run(std::string("run ") + MPCDE_SCENARIO_DIR +
                                "/single_open.yaml --out /tmp/mpcde_cli_mcap --set duration_s=1 --mcap");
  EXPECT_EQ(with_mcap.exit_code, 0) << with_mcap.output;
  EXPECT_EQ(file_bytes("/tmp/mpcde_cli_mcap/run.mcap").substr(0, 8), std::string("\x89MCAP0\r\n", 8));
}

// The same flight on every CPU: with every optimised build turned off (the baseline builds of the
// detector's convolution and of the distance transforms, OpenCV's dispatch, glibc's builds of
// libm) a run's log is byte-identical to the default one.
TEST(MpcdeCli, ARunFliesTheSameWithTheOptimisedKernelsTurnedOff) {
  const std::string scenario = std::string(MPCDE_SCENARIO_DIR) + "/cross2.yaml --set duration_s=9";
  const Outcome fast = mpcde::testing::run_command(std::string(mpcde::testing::kAsAUserStartsIt) + MPCDE_BIN +
                                                   " run " + scenario + " --out /tmp/mpcde_cli_kernels_default");
  ASSERT_EQ(fast.exit_code, 0) << fast.output;
  const Outcome slow = mpcde::testing::run_command(
      std::string(mpcde::testing::kAsOnTheOldestCpu) + MPCDE_BIN + " run " + scenario + " --out /tmp/mpcde_cli_kernels_baseline");
  ASSERT_EQ(slow.exit_code, 0) << slow.output;
  const std::string log = file_bytes("/tmp/mpcde_cli_kernels_default/run.lcmlog");
  EXPECT_TRUE(log == file_bytes("/tmp/mpcde_cli_kernels_baseline/run.lcmlog"));

  // The run is one where the detector matters: the drones see each other.
  int seen = 0;
  lcm::LogFile in("/tmp/mpcde_cli_kernels_default/run.lcmlog", "r");
  while (const lcm::LogEvent* e = in.readNextEvent()) {
    mpcde::detection_list_t detections;
    const std::string channel = e->channel;
    if (channel.size() > 11 && channel.substr(channel.size() - 11) == "/DETECTIONS" &&
        detections.decode(e->data, 0, e->datalen) > 0) {
      seen += detections.num_detections;
    }
  }
  EXPECT_GT(seen, 0);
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

// Live, a drone behind the PX4 bridge: the bridge is a process under the drone's deputy and
// reaches the simulator's test vehicle over UDP on loopback; it takes off from the ground.
TEST(MpcdeCli, LiveModeFliesADroneThroughThePx4BridgeProcess) {
  const Outcome o = run(std::string("run ") + MPCDE_SCENARIO_DIR +
                        "/single_open.yaml --realtime --base-port 7860 --out /tmp/mpcde_live_px4"
                        " --set duration_s=5 --set pilot=scripted --set bridge=mavlink");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const auto pos = o.output.find("logs in ");
  ASSERT_NE(pos, std::string::npos) << o.output;
  const std::string dir = o.output.substr(pos + 8, o.output.find(';', pos) - pos - 8);
  std::ifstream bridge_log(dir + "/drone1/px4_bridge.log");
  std::stringstream bridge;
  bridge << bridge_log.rdbuf();
  EXPECT_NE(bridge.str().find("--mavlink udp://127.0.0.1:8861"), std::string::npos) << bridge.str();
  EXPECT_NE(bridge.str().find("arming -> takeoff"), std::string::npos) << bridge.str();
  EXPECT_NE(bridge.str().find("takeoff -> fly"), std::string::npos) << bridge.str();
}

// The default demo with every drone behind its own PX4 bridge and test vehicle, from the ground:
// it succeeds as the direct run does (docs/px4.md, modules/px4_bridge/README.md: its paths).
TEST(MpcdeCli, TheDefaultDemoFliesThroughThePx4BridgeToo) {
  const Outcome o = run(std::string("run ") + MPCDE_SCENARIO_DIR + "/default.yaml --set bridge=mavlink --out /tmp/mpcde_px4_demo");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  std::ifstream in("/tmp/mpcde_px4_demo/result.json");
  const nlohmann::json r = nlohmann::json::parse(in);
  EXPECT_TRUE(r["success"].get<bool>()) << r.dump(2);
  EXPECT_EQ(r["drones"].size(), 6u);
  EXPECT_TRUE(r["collisions"].empty());
  for (const auto& p : r["problems"]) EXPECT_NE(p["module"], "px4_bridge") << p.dump();
}

TEST(MpcdeCli, BatchRunsEverySeedOfEveryVariantAndResumes) {
  const std::string suite = write_tiny_suite("mpcde_suite.yaml", 2, 1.5);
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

namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// The (variant, seed) of every result under OUT/runs.
std::set<std::string> results_in(const std::filesystem::path& out) {
  std::set<std::string> found;
  if (!std::filesystem::exists(out / "runs")) return found;
  for (const auto& e : std::filesystem::recursive_directory_iterator(out / "runs")) {
    if (e.path().filename() == "result.json") {
      found.insert(e.path().parent_path().parent_path().filename().string() + "/" +
                   e.path().parent_path().filename().string());
    }
  }
  return found;
}

}  // namespace

TEST(MpcdeCli, ShardsShareASuiteWithoutOverlapAndMergeIntoTheTableOfOneBatch) {
  // Three seeds of two variants: six runs; the reference is the same suite in one batch.
  const std::string suite = write_tiny_suite("mpcde_shard_suite.yaml", 3, 1.0);
  const std::filesystem::path whole = "/tmp/mpcde_shard_whole", merged = "/tmp/mpcde_shard_merged";
  const std::filesystem::path shard[2] = {"/tmp/mpcde_shard_1", "/tmp/mpcde_shard_2"};
  for (const auto& d : {whole, merged, shard[0], shard[1]}) std::filesystem::remove_all(d);
  ASSERT_EQ(run("batch " + suite + " --cores 2 --out " + whole.string()).exit_code, 0);

  // Each shard in its own folder: 3 runs each, disjoint, together the suite.
  std::set<std::string> all;
  for (int i = 0; i < 2; ++i) {
    const Outcome o = run("batch " + suite + " --cores 2 --shard " + std::to_string(i + 1) +
                          "/2 --out " + shard[i].string());
    ASSERT_EQ(o.exit_code, 0) << o.output;
    EXPECT_NE(o.output.find("6 runs, 0 done before, 3 to run (shard " + std::to_string(i + 1) + "/2)"),
              std::string::npos) << o.output;
    const std::set<std::string> mine = results_in(shard[i]);
    EXPECT_EQ(mine.size(), 3u);
    for (const std::string& r : mine) EXPECT_TRUE(all.insert(r).second) << r << " in both shards";
  }
  EXPECT_EQ(all, results_in(whole));
  // A shard resumed runs nothing it has; one run removed is run again, and only it.
  const std::string removed = *results_in(shard[1]).begin();
  std::filesystem::remove_all(shard[1] / "runs" / removed);
  Outcome o = run("batch " + suite + " --cores 2 --shard 2/2 --out " + shard[1].string());
  EXPECT_NE(o.output.find("6 runs, 2 done before, 1 to run (shard 2/2)"), std::string::npos) << o.output;

  // Merged, the tables are those of the one batch (runs are deterministic), and nothing ran.
  o = run("batch " + suite + " --tables-only --out " + merged.string() + " --merge " +
          shard[0].string() + " --merge " + shard[1].string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("6 runs merged"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("6 runs, 6 done before, 0 to run"), std::string::npos) << o.output;
  EXPECT_EQ(read_text(merged / "table.csv"), read_text(whole / "table.csv"));
  EXPECT_EQ(read_text(merged / "runs.csv"), read_text(whole / "runs.csv"));
  // Tables only: nothing runs for a missing run, the table counts what is there, and the exit
  // status says a run of the selection has no result.
  std::filesystem::remove_all(merged / "runs" / removed);
  o = run("batch " + suite + " --tables-only --out " + merged.string());
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_NE(o.output.find("6 runs, 5 done before, 0 to run"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("1 runs of the selection have no result"), std::string::npos) << o.output;
  EXPECT_EQ(results_in(merged).size(), 5u);
  // A shard folder that does not exist (a shard that never started) is skipped with a note.
  o = run("batch " + suite + " --tables-only --out " + merged.string() + " --merge " +
          shard[1].string() + " --merge /tmp/mpcde_no_such_folder");
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("--merge /tmp/mpcde_no_such_folder is not a folder: skipped"), std::string::npos)
      << o.output;
  EXPECT_NE(o.output.find("1 runs merged"), std::string::npos) << o.output;
  EXPECT_EQ(read_text(merged / "table.csv"), read_text(whole / "table.csv"));

  for (const std::string bad : {"0/2", "3/2", "1/0", "2", "a/b", "1/2/3", ""}) {
    o = run("batch " + suite + " --shard '" + bad + "' --out " + merged.string());
    EXPECT_EQ(o.exit_code, 2) << bad << ": " << o.output;
    EXPECT_NE(o.output.find("mpcde batch: --shard '" + bad + "'"), std::string::npos) << o.output;
  }
}

TEST(MpcdeCli, BatchSeedsRunsOnlyThoseSeedsAndRefusesSeedsOutsideTheSuite) {
  const std::string suite = write_tiny_suite("mpcde_seeds_suite.yaml", 4, 1.0);
  const std::filesystem::path out = "/tmp/mpcde_batch_seeds";
  std::filesystem::remove_all(out);
  Outcome o = run("batch " + suite + " --out " + out.string() + " --seeds 3-4 --seeds 1 --variant fast");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("8 runs, 0 done before, 3 to run"), std::string::npos) << o.output;
  for (int seed = 1; seed <= 4; ++seed) {
    const auto result = [&](const std::string& variant) {
      return std::filesystem::exists(out / "runs" / variant / ("seed" + std::to_string(seed)) / "result.json");
    };
    EXPECT_EQ(result("fast"), seed != 2) << "seed " << seed;
    EXPECT_FALSE(result("slow")) << "seed " << seed;
  }

  const std::vector<std::pair<std::string, std::string>> refused = {
      {"5", "'5' is not within the suite's seeds 1-4"},
      {"0-2", "'0-2' is not within the suite's seeds 1-4"},
      {"4-5", "'4-5' is not within the suite's seeds 1-4"},
      {"3-2", "'3-2': FIRST is after LAST"},
      {"2-", "'2-': expected a seed N or a range FIRST-LAST"},
      {"+3", "'+3': expected"},
      {"1,2", "'1,2': expected"}};
  for (const auto& [bad, message] : refused) {
    o = run("batch " + suite + " --out " + out.string() + " --seeds " + bad);
    EXPECT_EQ(o.exit_code, 2) << bad << ": " << o.output;
    EXPECT_NE(o.output.find("mpcde batch: --seeds " + message), std::string::npos) << bad << ": " << o.output;
  }
  EXPECT_FALSE(std::filesystem::exists(out / "runs" / "slow" / "seed4"));
}

// A finished run's folder, written by hand: two drones 0.5 m apart passing head-on at 1 m/s
// (within 1.5 m from 3.30 s on); with TRACKS, drone 1 holds a track of drone 2 on the spot and
// drone 2 an empty list.
void write_passing_run(const std::filesystem::path& dir, bool tracks) {
  std::filesystem::create_directories(dir);
  const nlohmann::json drone = {{"reached_goal", false}, {"time_to_goal_s", nullptr}, {"observed_area_m2", 0.0}};
  // The inputs a run of the suite below stores: its seed and (no variant sets any) overrides.
  std::ofstream(dir / "result.json") << nlohmann::json{{"seed", 1},
                                                       {"overrides", nlohmann::json::array()},
                                                       {"success", false},
                                                       {"collisions", nlohmann::json::array()},
                                                       {"min_interdrone_distance_m", 0.5},
                                                       {"sim_time_s", 4.0},
                                                       {"drones", {drone, drone}}}
                                            .dump();
  mpcde::testing::TestLog log((dir / "run.lcmlog").string());
  for (int64_t utime = 0; utime < 4000000; utime += 20000) {
    const double t = utime * 1e-6;
    mpcde::world_truth_t truth{};
    truth.utime = utime;
    for (const auto& [id, x, y] : {std::tuple{1, -4 + t, -0.25}, std::tuple{2, 4 - t, 0.25}}) {
      mpcde::drone_truth_t d{};
      d.id = id;
      d.pose.position[0] = x;
      d.pose.position[1] = y;
      d.pose.position[2] = 1.0;
      d.pose.orientation[0] = 1.0;
      truth.drones.push_back(d);
    }
    truth.num_drones = 2;
    log.write(utime, "WORLD/WORLD_TRUTH", truth);
    if (!tracks || utime % 200000 != 0) continue;
    mpcde::track_list_t of_2{};
    of_2.utime = utime;
    mpcde::track_t track{};
    track.status = mpcde::track_t::STATUS_ACTIVE;
    track.position[0] = 4 - t;
    track.position[1] = 0.25;
    track.position[2] = 1.0;
    track.velocity[0] = -1.0;
    of_2.tracks = {track};
    of_2.num_tracks = 1;
    log.write(utime, "D1/TRACKS", of_2);
    mpcde::track_list_t empty{};
    empty.utime = utime;
    log.write(utime, "D2/TRACKS", empty);
  }
}

TEST(MpcdeCli, BatchTablesCountTheEncountersInTheRunLogs) {
  const std::string suite = write_scenario("mpcde_encounter_suite.yaml", std::string(R"(name: encounters
scenario: )") + MPCDE_SCENARIO_DIR + R"(/single_open.yaml
seeds: {first: 1, count: 1}
variants: [{name: tracked}, {name: untracked}]
)");
  const std::filesystem::path out = "/tmp/mpcde_batch_encounters";
  std::filesystem::remove_all(out);
  write_passing_run(out / "runs" / "tracked" / "seed1", true);
  write_passing_run(out / "runs" / "untracked" / "seed1", false);
  const Outcome o = run("batch " + suite + " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("2 runs, 2 done before, 0 to run"), std::string::npos) << o.output;
  auto lines_of = [](const std::filesystem::path& path) {
    std::ifstream in(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  };
  const auto table = lines_of(out / "table.csv");
  ASSERT_EQ(table.size(), 3u);
  EXPECT_NE(table[0].find(",encounters,mutual_encounter_rate,neither_encounter_rate"), std::string::npos) << table[0];
  // One encounter, seen by drone 1 only: neither mutual nor unseen.
  EXPECT_EQ(table[1].substr(table[1].size() - 14), ",1,0.000,0.000") << table[1];
  // No tracker logged: the shares are unknown, not zero.
  EXPECT_EQ(table[2].substr(table[2].size() - 6), ",1,-,-") << table[2];
  const auto runs = lines_of(out / "runs.csv");
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_EQ(runs[1].substr(runs[1].size() - 6), ",1,0,0") << runs[1];
  const auto md = lines_of(out / "table.md");
  EXPECT_NE(md.back().find("| 1: - / - |"), std::string::npos) << md.back();
  EXPECT_NE(md[md.size() - 2].find("| 1: 0 % / 0 % |"), std::string::npos) << md[md.size() - 2];

  // A run whose log is gone still counts in the table, with a warning and no encounters.
  std::filesystem::remove(out / "runs" / "untracked" / "seed1" / "run.lcmlog");
  const Outcome without_log = run("batch " + suite + " --out " + out.string());
  ASSERT_EQ(without_log.exit_code, 0) << without_log.output;
  EXPECT_NE(without_log.output.find("untracked/seed1/run.lcmlog"), std::string::npos) << without_log.output;
  EXPECT_NE(without_log.output.find("(no encounters counted)"), std::string::npos) << without_log.output;
  const std::string row = lines_of(out / "table.csv")[2];
  EXPECT_EQ(row.rfind("untracked,1,", 0), 0u) << row;
  EXPECT_EQ(row.substr(row.size() - 6), ",0,-,-") << row;
  const std::string run_row = lines_of(out / "runs.csv")[2];
  EXPECT_EQ(run_row.substr(run_row.size() - 6), "4.0,,,") << run_row;  // unknown, not zero

  // A result of other inputs (here another seed's, as after the suite was edited) is neither
  // reused nor counted, and says so.
  for (const auto& [key, value] : {std::pair{"seed", nlohmann::json(7)},
                                   std::pair{"overrides", nlohmann::json({"vehicle.max_vel=2.0"})}}) {
    const auto stored = out / "runs" / "untracked" / "seed1" / "result.json";
    nlohmann::json r = nlohmann::json::parse(std::ifstream(stored));
    r["seed"] = 1;
    r["overrides"] = nlohmann::json::array();
    r[key] = value;
    std::ofstream(stored) << r.dump();
    const Outcome stale = run("batch " + suite + " --out " + out.string() + " --variant tracked");
    ASSERT_EQ(stale.exit_code, 0) << stale.output;
    EXPECT_NE(stale.output.find("untracked/seed1 holds a run of other inputs (its " + std::string(key) +
                                " differs): not reused"),
              std::string::npos)
        << stale.output;
    EXPECT_NE(stale.output.find("2 runs, 1 done before, 0 to run"), std::string::npos) << stale.output;
    EXPECT_EQ(lines_of(out / "table.csv")[2].rfind("untracked,0,", 0), 0u) << lines_of(out / "table.csv")[2];
  }
}

TEST(MpcdeCli, GenerateWritesTheFamilysScenarioAndRefusesUnknownFamilies) {
  Outcome o = run("generate --list");
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_EQ(o.output, "crossing\nconverging\novertaking\ncorridor\ncircle\nrandom\n");
  const std::string path = (std::filesystem::temp_directory_path() / "mpcde_generated.yaml").string();
  o = run("generate corridor --seed 5 --max-vel 2 --out " + path);
  ASSERT_EQ(o.exit_code, 0) << o.output;
  const Outcome again = run("generate corridor --seed 5 --max-vel 2");
  std::ifstream in(path);
  std::stringstream written;
  written << in.rdbuf();
  EXPECT_EQ(written.str(), again.output);
  EXPECT_NE(written.str().find("max_vel: 2,"), std::string::npos) << written.str();
  o = run("run " + path + " --set pilot=scripted --set 'latency_s={}' --set duration_s=0.2 --out /tmp/mpcde_generated_run");
  EXPECT_EQ(o.exit_code, 0) << o.output;
  o = run("generate spiral");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find("mpcde generate: unknown encounter family 'spiral' (known: crossing, converging"),
            std::string::npos)
      << o.output;
}

TEST(MpcdeCli, BatchOfFamiliesGeneratesEachRunsScenarioAndTablesEveryFamily) {
  const std::string suite = write_scenario("mpcde_families_suite.yaml", R"(name: families
families: [overtaking, corridor]
seeds: {first: 3, count: 1}
variants:
  - {name: scripted, max_vel: 2.0, set: [pilot=scripted, "latency_s={}", duration_s=0.3]}
)");
  const std::filesystem::path out = "/tmp/mpcde_batch_families";
  std::filesystem::remove_all(out);
  Outcome o = run("batch " + suite + " --out " + out.string());
  ASSERT_EQ(o.exit_code, 0) << o.output;
  EXPECT_NE(o.output.find("2 runs, 0 done before, 2 to run"), std::string::npos) << o.output;
  for (const char* family : {"overtaking", "corridor"}) {
    const std::filesystem::path dir = out / "runs" / "scripted" / family / "seed3";
    std::ifstream in(dir / "scenario.yaml");
    std::stringstream scenario;
    scenario << in.rdbuf();
    EXPECT_EQ(scenario.str(), run(std::string("generate ") + family + " --seed 3 --max-vel 2").output);
    std::ifstream result(dir / "result.json");
    const auto r = nlohmann::json::parse(result);
    EXPECT_EQ(r["scenario"], std::string(family) + "_seed3");
  }
  std::ifstream table(out / "table.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(table, line);) rows.push_back(line.substr(0, line.find(',', line.find(',') + 1)));
  EXPECT_EQ(rows, (std::vector<std::string>{"variant,runs", "scripted/overtaking,1", "scripted/corridor,1",
                                            "scripted/all,2"}));
  o = run("batch " + suite + " --out " + out.string() + " --variant '*/corridor'");
  EXPECT_NE(o.output.find("2 runs, 2 done before, 0 to run"), std::string::npos) << o.output;

  const std::string bad = write_scenario("mpcde_bad_families.yaml", R"(name: bad
families: [overtaking, spiral]
seeds: {first: 1, count: 1}
variants: [{name: a, max_vel: 1.0}]
)");
  o = run("batch " + bad);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find("key 'families': 'spiral' is not one of: crossing,"), std::string::npos) << o.output;
  const std::string no_speed = write_scenario("mpcde_families_no_speed.yaml", R"(name: bad
families: [overtaking]
seeds: {first: 1, count: 1}
variants: [{name: a}]
)");
  o = run("batch " + no_speed);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.output.find("max_vel"), std::string::npos) << o.output;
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

namespace {

// The pids of PARENT's children, from /proc.
std::vector<int> children_of(int parent) {
  std::vector<int> pids;
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    std::ifstream stat(entry.path() / "stat");
    std::string text;
    if (!std::getline(stat, text)) continue;
    const auto close = text.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(text.substr(close + 2));
    char state = 0;
    int ppid = 0;
    fields >> state >> ppid;
    if (ppid == parent && state != 'Z') pids.push_back(std::stoi(entry.path().filename().string()));
  }
  return pids;
}

bool alive(int pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return false;
  const auto close = text.rfind(')');
  return close != std::string::npos && text[close + 2] != 'Z';
}

// The pid of a live process whose command name starts with NAME and whose environment holds
// ENTRY (the bus URL procman gave it), or 0.
int find_process(const std::string& name, const std::string& entry) {
  for (const auto& dir : std::filesystem::directory_iterator("/proc")) {
    const std::string pid = dir.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream comm(dir.path() / "comm");
    std::string command;
    std::getline(comm, command);
    if (command.rfind(name, 0) != 0) continue;
    std::ifstream environ(dir.path() / "environ", std::ios::binary);
    const std::string env((std::istreambuf_iterator<char>(environ)), std::istreambuf_iterator<char>());
    if (env.find(entry) != std::string::npos && alive(std::stoi(pid))) return std::stoi(pid);
  }
  return 0;
}

}  // namespace

TEST(MpcdeCli, ALiveRunRecordsTheRespawnsOfItsModules) {
  // The scripted pilot killed mid-run: its deputy respawns it, and result.json says when.
  const std::filesystem::path out = "/tmp/mpcde_live_respawn";
  std::filesystem::remove_all(out);
  const std::string scenario = std::string(MPCDE_SCENARIO_DIR) + "/single_open.yaml";
  const pid_t launcher = fork();
  ASSERT_GE(launcher, 0);
  if (launcher == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(MPCDE_BIN, MPCDE_BIN, "run", scenario.c_str(), "--realtime", "--base-port", "7780",
          "--out", out.c_str(), "--set", "duration_s=5", "--set", "pilot=scripted",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int pilot = 0;
  for (int i = 0; i < 100 && !pilot; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    pilot = find_process("mpcde-scripted", "LCM_DEFAULT_URL=udpm://239.255.76.67:7781");
  }
  ASSERT_NE(pilot, 0) << "no scripted pilot on drone 1's bus";
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pilot, SIGKILL);
  int status = 0;
  waitpid(launcher, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << status;
  std::ifstream in(out / "result.json");
  const nlohmann::json result = nlohmann::json::parse(in);
  ASSERT_EQ(result["restarts"].size(), 1u) << result.dump(2);
  EXPECT_EQ(result["restarts"][0]["drone"], 1);
  EXPECT_EQ(result["restarts"][0]["module"], "scripted_pilot");
  EXPECT_NE(result["restarts"][0]["cause"].get<std::string>().find("exit code -9"), std::string::npos);
  // In simulated time, which starts once every module is ready (later than the kill, under load).
  EXPECT_GE(result["restarts"][0]["at_s"].get<double>(), 0.0);
  EXPECT_LT(result["restarts"][0]["at_s"].get<double>(), 5.0);
}

TEST(MpcdeCli, ARunDiesWithItsBatchAndLeavesNoResult) {
  // A batch killed outright (kill -9) leaves no run going on behind it, and the run's folder no
  // result: a resumed batch runs it again, alone in the folder.
  const std::string suite = write_tiny_suite("mpcde_orphan_suite.yaml", 1, 60);
  const std::filesystem::path out = "/tmp/mpcde_batch_orphans";
  std::filesystem::remove_all(out);
  const pid_t batch = fork();
  ASSERT_GE(batch, 0);
  if (batch == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(MPCDE_BIN, MPCDE_BIN, "batch", suite.c_str(), "--out", out.c_str(), "--cores", "1",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  std::vector<int> runs;
  for (int i = 0; i < 200 && runs.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    runs = children_of(batch);
  }
  ASSERT_EQ(runs.size(), 1u) << "the batch started its run";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_TRUE(alive(runs[0]));
  kill(batch, SIGKILL);
  waitpid(batch, nullptr, 0);
  bool gone = false;
  for (int i = 0; i < 100 && !gone; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    gone = !alive(runs[0]);
  }
  EXPECT_TRUE(gone) << "run " << runs[0] << " outlived its batch";
  if (!gone) kill(runs[0], SIGKILL);
  EXPECT_FALSE(std::filesystem::exists(out / "runs" / "slow" / "seed1" / "result.json"));
}
