// `mpcde-log analyze | video | bars` as a user runs them: on a synthetic run folder whose answers
// are known (two drones on straight lines), on a damaged one, on bad input, and on one real run.
#include "mpcde/track_list_t.hpp"
#include "mpcde/world_obstacles_t.hpp"
#include "mpcde/world_truth_t.hpp"
#include "mpcde/yaw_plan_t.hpp"

#include "mpcde/test_support/command.hpp"
#include "mpcde/test_support/log.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace fs = std::filesystem;

namespace {

using Outcome = mpcde::testing::CommandOutcome;
using mpcde::testing::run_command;

Outcome mpcde_log(const std::string& args) { return run_command(std::string(MPCDE_LOG_BIN) + " " + args); }

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "mpcde_analysis_test" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A CSV table as rows of column -> text.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::map<std::string, std::string>> rows;
  std::string line;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> fields;
    std::stringstream s(l);
    for (std::string f; std::getline(s, f, ',');) fields.push_back(f);
    if (!l.empty() && l.back() == ',') fields.push_back("");
    return fields;
  };
  if (!std::getline(in, line)) return rows;
  header = split(line);
  while (std::getline(in, line)) {
    const auto fields = split(line);
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < fields.size(); ++i) row[header[i]] = fields[i];
    rows.push_back(row);
  }
  return rows;
}

double num(const std::map<std::string, std::string>& row, const std::string& column) {
  return std::stod(row.at(column));
}

// Two drones for 4 s: drone 1 along y = -g from x = -4 at +1 m/s facing +x, drone 2 along y = g
// from x = 4 at -1 m/s facing -x, g = 1 m unless given; their distance is sqrt((8 - 2t)^2 + 4g^2). A pillar at (0, 3)
// and a wall at (0, -3.5). Drone 1 plans in mode EXPLORING before 2 s and OBSERVING after, and
// result.json says it hit the wall at 2 s.
constexpr int64_t kTruthPeriodUs = 20000;  // the simulator's 50 Hz
constexpr int64_t kEndUs = 4000000;

const char* const kScenario = R"(name: two_lines
seed: 1
duration_s: 10
world:
  bounds: {min: [-5, -5, 0], max: [5, 5, 3]}
  obstacles:
    - {type: cylinder, center: [0, 3], radius: 0.3}
    - {type: box, center: [0, -3.5], size: [1.0, 0.4], yaw: 0.0}
drones:
  - {id: 1, start: [-4, -1, 1], yaw: 0.0, goal: [4, -1, 1]}
  - {id: 2, start: [4, 1, 1], yaw: 3.14159265, goal: [-4, 1, 1]}
)";

mpcde::drone_truth_t truth_of(int id, double x, double y, double yaw, double vx) {
  mpcde::drone_truth_t d{};
  d.id = id;
  d.pose.position[0] = x;
  d.pose.position[1] = y;
  d.pose.position[2] = 1.0;
  d.pose.orientation[0] = std::cos(yaw / 2);
  d.pose.orientation[3] = std::sin(yaw / 2);
  d.velocity[0] = vx;
  return d;
}

mpcde::world_obstacles_t obstacles_message(int64_t utime) {
  mpcde::world_obstacles_t w{};
  w.utime = utime;
  w.bounds_min[0] = w.bounds_min[1] = -5;
  w.bounds_max[0] = w.bounds_max[1] = 5;
  w.bounds_max[2] = 3;
  mpcde::obstacle_t pillar{};
  pillar.shape = mpcde::obstacle_t::SHAPE_CYLINDER;
  pillar.z_max = 3;
  pillar.center[1] = 3;
  pillar.radius = 0.3;
  mpcde::obstacle_t wall{};
  wall.shape = mpcde::obstacle_t::SHAPE_POLYGON;
  wall.z_max = 3;
  wall.center[1] = -3.5;
  wall.vertex_x = {-0.5, 0.5, 0.5, -0.5};
  wall.vertex_y = {-3.7, -3.7, -3.3, -3.3};
  wall.num_vertices = 4;
  w.obstacles = {pillar, wall};
  w.num_obstacles = 2;
  return w;
}

// Writes more events into the synthetic log at each truth sample's time.
using ExtraEvents = std::function<void(mpcde::testing::TestLog&, int64_t utime)>;

// Writes the synthetic run folder; EXTRA_DRONE adds a drone the scenario does not have.
fs::path synthetic_run(const std::string& name, bool extra_drone = false, double half_gap_m = 1.0,
                       const ExtraEvents& extra = {}) {
  const fs::path dir = fresh_dir(name);
  std::ofstream(dir / "scenario.yaml") << kScenario;
  const nlohmann::json result = {
      {"scenario", "two_lines"}, {"scenario_file", (dir / "scenario.yaml").string()},
      {"overrides", nlohmann::json::array()}, {"seed", 1}, {"success", false}, {"sim_time_s", 4.0},
      {"collisions", {{{"time_s", 2.0}, {"kind", "obstacle"}, {"ids", {1}}, {"obstacle", 1}}}},
      {"drones", {{{"id", 1}, {"observed_area_m2", 0.0}}, {{"id", 2}, {"observed_area_m2", 0.0}}}}};
  std::ofstream(dir / "result.json") << result.dump(2);

  mpcde::testing::TestLog log((dir / "run.lcmlog").string());
  for (int64_t utime = 0; utime < kEndUs; utime += kTruthPeriodUs) {
    const double t = utime * 1e-6;
    if (utime % 1000000 == 0) log.write(utime, "WORLD/WORLD_OBSTACLES", obstacles_message(utime));
    mpcde::world_truth_t truth{};
    truth.utime = utime;
    truth.drones = {truth_of(1, -4 + t, -half_gap_m, 0, 1), truth_of(2, 4 - t, half_gap_m, M_PI, -1)};
    if (extra_drone) truth.drones.push_back(truth_of(3, 0, 0, 0, 0));
    truth.num_drones = int32_t(truth.drones.size());
    log.write(utime, "WORLD/WORLD_TRUTH", truth);
    if (utime % 100000 == 0) {
      mpcde::yaw_plan_t plan{};
      plan.utime = utime;
      plan.mode = t < 2 ? mpcde::yaw_plan_t::MODE_EXPLORING : mpcde::yaw_plan_t::MODE_OBSERVING;
      plan.safety_margin_s = 1.5;
      plan.step_s = 0.1;
      plan.yaw = {0.25};
      plan.yaw_rate = {0.0};
      plan.num_steps = 1;
      log.write(utime, "D1/YAW_PLAN", plan);
    }
    if (extra) extra(log, utime);
  }
  return dir;
}

// The row of TABLE at time T_S for drone ID.
std::map<std::string, std::string> row_at(const fs::path& table, double t_s, int id) {
  for (const auto& row : read_csv(table)) {
    if (std::abs(num(row, "t_s") - t_s) < 1e-6 && row.at("id") == std::to_string(id)) return row;
  }
  ADD_FAILURE() << "no row at t = " << t_s << " for drone " << id << " in " << table;
  return {};
}

bool is_png(const fs::path& path) {
  const std::string bytes = read_text(path);
  return bytes.size() > 20000 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

}  // namespace

TEST(AnalysisTables, NearestDistancesFollowTheKnownLines) {
  const fs::path dir = synthetic_run("nearest");
  const Outcome out = mpcde_log("analyze " + dir.string() + " --no-plots");
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("wrote " + (dir / "nearest.csv").string()), std::string::npos) << out.output;
  for (double t : {0.0, 1.0, 2.0, 3.0, 3.5}) {
    const double expected = std::hypot(8 - 2 * t, 2.0);
    for (int id : {1, 2}) {
      const auto row = row_at(dir / "nearest.csv", t, id);
      EXPECT_NEAR(num(row, "distance_m"), expected, 1e-4) << "t = " << t;
      EXPECT_EQ(row.at("nearest_id"), id == 1 ? "2" : "1");
    }
  }
  EXPECT_EQ(read_csv(dir / "nearest.csv").size(), 2u * 200);  // every truth sample
}

TEST(AnalysisTables, PathsAtTenHertz) {
  const fs::path dir = synthetic_run("paths");
  ASSERT_EQ(mpcde_log("analyze " + dir.string() + " --no-plots --out " + (dir / "tables").string()).exit_code, 0);
  const fs::path paths = dir / "tables" / "paths.csv";
  EXPECT_EQ(read_csv(paths).size(), 2u * 40);
  const auto one = row_at(paths, 1.5, 1);
  EXPECT_NEAR(num(one, "x_m"), -2.5, 1e-4);
  EXPECT_NEAR(num(one, "y_m"), -1.0, 1e-4);
  EXPECT_NEAR(num(one, "yaw_rad"), 0.0, 1e-4);
  EXPECT_NEAR(num(one, "speed_mps"), 1.0, 1e-4);
  const auto two = row_at(paths, 3.9, 2);
  EXPECT_NEAR(num(two, "x_m"), 0.1, 1e-4);
  EXPECT_NEAR(std::abs(num(two, "yaw_rad")), M_PI, 1e-4);
}

TEST(AnalysisTables, ObstaclesModesAndCollisions) {
  const fs::path dir = synthetic_run("obstacles");
  ASSERT_EQ(mpcde_log("analyze " + dir.string() + " --no-plots").exit_code, 0);
  const auto obstacles = read_csv(dir / "obstacles.csv");
  ASSERT_EQ(obstacles.size(), 2u);
  EXPECT_EQ(obstacles[0].at("shape"), "cylinder");
  EXPECT_NEAR(num(obstacles[0], "center_y_m"), 3.0, 1e-9);
  EXPECT_NEAR(num(obstacles[0], "radius_m"), 0.3, 1e-9);
  EXPECT_EQ(obstacles[1].at("shape"), "polygon");
  EXPECT_EQ(obstacles[1].at("vertices_xy_m"), "-0.5000 -3.7000 0.5000 -3.7000 0.5000 -3.3000 -0.5000 -3.3000");

  const auto modes = read_csv(dir / "yaw_modes.csv");
  ASSERT_EQ(modes.size(), 40u);
  EXPECT_EQ(row_at(dir / "yaw_modes.csv", 1.9, 1).at("mode_name"), "exploring");
  EXPECT_EQ(row_at(dir / "yaw_modes.csv", 2.0, 1).at("mode_name"), "observing");
  EXPECT_NEAR(num(modes[0], "planned_yaw_rad"), 0.25, 1e-9);

  const auto collisions = read_csv(dir / "collisions.csv");
  ASSERT_EQ(collisions.size(), 1u);
  EXPECT_EQ(collisions[0].at("kind"), "obstacle");
  EXPECT_EQ(collisions[0].at("ids"), "1");
  EXPECT_NEAR(num(collisions[0], "x_m"), -2.0, 1e-4);  // drone 1's true position at 2 s
  EXPECT_NEAR(num(collisions[0], "y_m"), -1.0, 1e-4);
}

TEST(AnalysisTables, ObservedCellsAndWhenTheyWereFirstSeen) {
  const fs::path dir = synthetic_run("observed");
  const Outcome out = mpcde_log("analyze " + dir.string() + " --no-plots");
  ASSERT_EQ(out.exit_code, 0) << out.output;
  std::map<std::pair<long, long>, double> first_seen;  // drone 1's cells, in 0.1 m units
  int cells_of_two = 0;
  for (const auto& row : read_csv(dir / "observed.csv")) {
    const double x = num(row, "x_m"), y = num(row, "y_m");
    EXPECT_GT(std::hypot(x, y - 3), 0.3) << "a cell inside the pillar: " << x << ", " << y;
    if (row.at("id") == "2") {
      ++cells_of_two;
      continue;
    }
    EXPECT_TRUE(first_seen.emplace(std::pair{std::lround(x * 100), std::lround(y * 100)}, num(row, "t_s")).second)
        << "cell listed twice";
  }
  // 1.9 m straight ahead of drone 1's camera at the start.
  ASSERT_TRUE(first_seen.count({-205, -105}));
  EXPECT_EQ(first_seen.at({-205, -105}), 0.0);
  // 5 m (the range) ahead of the camera (0.05 m before the body) once x_camera >= -1.05: at
  // t >= 2.9 s, so in the first depth frame after, 15 Hz on 2 ms physics steps: 2.934 s.
  ASSERT_TRUE(first_seen.count({395, -105}));
  EXPECT_NEAR(first_seen.at({395, -105}), 2.934, 1e-9);
  EXPECT_FALSE(first_seen.count({-455, -105}));  // behind the start: never in view

  const auto area = read_csv(dir / "observed_area.csv");
  ASSERT_EQ(area.size(), 2u);
  EXPECT_EQ(num(area[0], "cells"), double(first_seen.size()));
  EXPECT_NEAR(num(area[0], "observed_area_m2"), 0.01 * first_seen.size(), 1e-9);
  EXPECT_EQ(num(area[1], "cells"), double(cells_of_two));
}

// One track in a list at UTIME: of the drone whose true position at UTIME is (x, y, 1) and
// velocity (vx, 0, 0), placed DY off it.
mpcde::track_t track_at(int8_t status, double x, double y, double vx, double dy) {
  mpcde::track_t track{};
  track.id = 7;
  track.status = status;
  track.position[0] = x;
  track.position[1] = y + dy;
  track.position[2] = 1.0;
  track.velocity[0] = vx;
  track.hits = 10;
  return track;
}

// Track lists of the synthetic lines 0.5 m apart (first within 1.5 m at 3.30 s, 1.4866 m apart).
using TracksAt = std::function<std::vector<mpcde::track_t>(double t)>;
struct TrackLists {
  TracksAt by_1, by_2;        // drone 1's tracks (of drone 2) and drone 2's, for a list at t
  double until_s = 4.0;       // no lists after
  int64_t period_us = 200000;
  int64_t delay_us = 0;       // logged this long after their utime (a multiple of 20 ms)
  bool extra_drone = false;   // a drone 3 standing at (0, 0, 1)
};

fs::path encounter_run(const std::string& name, const TrackLists& lists) {
  constexpr double kHalfGap = 0.25;
  return synthetic_run(name, lists.extra_drone, kHalfGap, [&](mpcde::testing::TestLog& log, int64_t now) {
    const int64_t utime = now - lists.delay_us;
    if (utime < 0 || utime % lists.period_us != 0 || utime * 1e-6 > lists.until_s) return;
    for (const auto& [channel, of] : {std::pair{"D1/TRACKS", &lists.by_1}, std::pair{"D2/TRACKS", &lists.by_2}}) {
      mpcde::track_list_t list{};
      list.utime = utime;
      list.tracks = (*of)(utime * 1e-6);
      list.num_tracks = int32_t(list.tracks.size());
      if (list.num_tracks > 0) log.write(now, channel, list);
    }
  });
}

using mpcde::track_t;
constexpr double kHalfGap = 0.25;
TracksAt of_2(int8_t status, double dy) {
  return [=](double t) { return std::vector{track_at(status, 4 - t, kHalfGap, -1, dy)}; };
}
TracksAt of_1(int8_t status, double dy) {
  return [=](double t) { return std::vector{track_at(status, -4 + t, -kHalfGap, 1, dy)}; };
}
std::vector<track_t> no_tracks(double) { return {}; }

TEST(AnalysisEncounters, EachPairsFirstCloseApproachSaysWhoHeldATrackOfWhom) {
  // Both see: an active track on the spot, an unseen one 0.2 m off.
  const fs::path mutual = encounter_run("encounter_mutual", {of_2(track_t::STATUS_ACTIVE, 0), of_1(track_t::STATUS_UNSEEN, 0.2)});
  // Drone 2's confirmed track is 1 m off (another drone's, say) and its track on the spot is tentative.
  const fs::path one_sided = encounter_run("encounter_one_sided", {of_2(track_t::STATUS_ACTIVE, 0), [](double t) {
    return std::vector{track_at(track_t::STATUS_ACTIVE, -4 + t, -kHalfGap, 1, 1.0),
                       track_at(track_t::STATUS_TENTATIVE, -4 + t, -kHalfGap, 1, 0)};
  }});
  // Drone 1's tracker fell silent at 2 s: its last list is too old at 3.3 s; drone 2 has none.
  TrackLists silent{of_2(track_t::STATUS_ACTIVE, 0), no_tracks};
  silent.until_s = 2.0;
  const fs::path neither = encounter_run("encounter_neither", silent);

  const Outcome total = mpcde_log("encounters " + mutual.string() + " " + one_sided.string() + " " + neither.string());
  ASSERT_EQ(total.exit_code, 0) << total.output;
  EXPECT_NE(total.output.find(one_sided.string() + ": mutual 0 (0 %), one-sided 1 (100 %), neither 0 (0 %) of 1"),
            std::string::npos) << total.output;
  EXPECT_NE(total.output.find("total, 3 runs: mutual 1 (33 %), one-sided 1 (33 %), neither 1 (33 %) of 3"),
            std::string::npos) << total.output;

  const Outcome analyzed = mpcde_log("analyze " + one_sided.string() + " --no-plots");
  ASSERT_EQ(analyzed.exit_code, 0) << analyzed.output;
  EXPECT_NE(analyzed.output.find("encounters within 1.5 m: mutual 0 (0 %), one-sided 1"), std::string::npos)
      << analyzed.output;
  const auto rows = read_csv(one_sided / "encounters.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(num(rows[0], "t_s"), 3.3, 1e-9);
  EXPECT_EQ(rows[0].at("id"), "1");
  EXPECT_EQ(rows[0].at("other_id"), "2");
  EXPECT_NEAR(num(rows[0], "distance_m"), std::hypot(1.4, 0.5), 1e-4);
  // The 3.2 s list predicted to 3.3 s: on the spot, not 0.1 m behind.
  EXPECT_NEAR(num(rows[0], "id_track_error_m"), 0.0, 1e-3);
  EXPECT_NEAR(num(rows[0], "other_track_error_m"), 1.0, 1e-3);
  EXPECT_EQ(rows[0].at("awareness"), "one-sided");

  ASSERT_EQ(mpcde_log("analyze " + mutual.string() + " --no-plots").exit_code, 0);
  const auto both = read_csv(mutual / "encounters.csv");
  ASSERT_EQ(both.size(), 1u);
  EXPECT_EQ(both[0].at("id_track_unseen"), "0");
  EXPECT_EQ(both[0].at("other_track_unseen"), "1");
  EXPECT_NEAR(num(both[0], "other_track_error_m"), 0.2, 1e-3);

  // Lines 2 m apart never come within 1.5 m.
  const fs::path apart = synthetic_run("encounter_apart");
  ASSERT_EQ(mpcde_log("analyze " + apart.string() + " --no-plots").exit_code, 0);
  EXPECT_TRUE(read_csv(apart / "encounters.csv").empty());
}

TEST(AnalysisEncounters, EveryPairCountsOnce) {
  // Drone 3 stands between the lines: drones 1 and 2 each pass within 1.5 m of it at 2.54 s,
  // before they pass each other. Drone 1's track of drone 2 is 1.48 m from drone 3: not of it.
  TrackLists lists{of_2(track_t::STATUS_ACTIVE, 0), no_tracks};
  lists.extra_drone = true;
  const fs::path dir = encounter_run("encounter_three", lists);
  const Outcome out = mpcde_log("encounters " + dir.string());
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("mutual 0 (0 %), one-sided 1 (33 %), neither 2 (67 %) of 3"), std::string::npos)
      << out.output;
}

TEST(AnalysisEncounters, AListCountsFromWhenItWasOnTheBus) {
  // Lists at 10 Hz, logged 40 ms after their states' time. The 3.3 s list, still on its way at
  // the encounter, holds a track 1 m off; the 3.2 s one, on the bus, the right one.
  TrackLists late{[](double t) { return of_2(track_t::STATUS_ACTIVE, t >= 3.25 ? 1.0 : 0.0)(t); }, no_tracks};
  late.period_us = 100000;
  late.delay_us = 40000;
  const fs::path dir = encounter_run("encounter_late", late);
  ASSERT_EQ(mpcde_log("analyze " + dir.string() + " --no-plots").exit_code, 0);
  const auto rows = read_csv(dir / "encounters.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(num(rows[0], "id_track_error_m"), 0.0, 1e-3);
}

TEST(AnalysisEncounters, RunsWithoutTracksAreLeftOutOfTheShares) {
  const fs::path tracked = encounter_run("encounter_tracked", {of_2(track_t::STATUS_ACTIVE, 0), of_1(track_t::STATUS_ACTIVE, 0)});
  const fs::path untracked = encounter_run("encounter_untracked", {no_tracks, no_tracks});
  const Outcome out = mpcde_log("encounters " + tracked.string() + " " + untracked.string());
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find(untracked.string() + ": 1, no tracks logged"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("total, 1 run: mutual 1 (100 %), one-sided 0 (0 %), neither 0 (0 %) of 1"),
            std::string::npos) << out.output;
  EXPECT_NE(out.output.find("left out or partial: 1 without tracks"), std::string::npos) << out.output;
  ASSERT_EQ(mpcde_log("analyze " + untracked.string() + " --no-plots").exit_code, 0);
  EXPECT_EQ(read_csv(untracked / "encounters.csv").at(0).at("awareness"), "-");
}

TEST(AnalysisEncounters, BadFoldersAreNamedAndTheRestCounted) {
  const fs::path good = encounter_run("encounter_good", {of_2(track_t::STATUS_ACTIVE, 0), of_1(track_t::STATUS_ACTIVE, 0)});
  // Cut at 90 %, after the encounter at 3.3 s of 4 s: it still counts.
  const fs::path cut = encounter_run("encounter_cut", {of_2(track_t::STATUS_ACTIVE, 0), no_tracks});
  fs::resize_file(cut / "run.lcmlog", fs::file_size(cut / "run.lcmlog") * 9 / 10);
  const Outcome out = mpcde_log("encounters " + good.string() + " /nonexistent/run " + cut.string());
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find("/nonexistent/run/run.lcmlog"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find((cut / "run.lcmlog").string() + ": truncated"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find(cut.string() + ": mutual 0 (0 %), one-sided 1"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("total, 2 runs: mutual 1 (50 %), one-sided 1 (50 %), neither 0 (0 %) of 2"),
            std::string::npos) << out.output;
  EXPECT_NE(out.output.find("2 damaged or unreadable"), std::string::npos) << out.output;
}

TEST(AnalysisDamage, TruncatedLogGivesPartialTablesAndExitTwo) {
  const fs::path dir = synthetic_run("truncated");
  const fs::path log = dir / "run.lcmlog";
  fs::resize_file(log, fs::file_size(log) / 2 + 7);  // into the middle of an event
  const Outcome out = mpcde_log("analyze " + dir.string());
  EXPECT_EQ(out.exit_code, 2) << out.output;
  EXPECT_NE(out.output.find(log.string() + ": truncated"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("at byte"), std::string::npos) << out.output;
  const auto paths = read_csv(dir / "paths.csv");
  ASSERT_FALSE(paths.empty());
  const double last = num(paths.back(), "t_s");
  EXPECT_GT(last, 1.0);
  EXPECT_LT(last, 3.0);
  EXPECT_TRUE(is_png(dir / "top_view.png"));  // the partial run is still drawn
  const nlohmann::json facts = nlohmann::json::parse(read_text(dir / "analysis.json"));
  EXPECT_NE(facts["log_damage"].get<std::string>().find("truncated"), std::string::npos);
}

TEST(AnalysisDamage, UndecodableMessageIsNamed) {
  const fs::path dir = synthetic_run("undecodable");
  {
    std::ofstream log(dir / "run.lcmlog", std::ios::app | std::ios::binary);
    mpcde::testing::TestLog((dir / "extra.lcmlog").string()).write_bytes(kEndUs, "WORLD/WORLD_TRUTH", {1, 2, 3});
    log << read_text(dir / "extra.lcmlog");
  }
  const Outcome out = mpcde_log("analyze " + dir.string() + " --no-plots");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find("on WORLD/WORLD_TRUTH does not decode as world_truth_t"), std::string::npos) << out.output;
  EXPECT_EQ(read_csv(dir / "paths.csv").size(), 2u * 40);  // everything before it
}

TEST(AnalysisBadInput, EachNamesTheFileAndExitsTwo) {
  const Outcome missing = mpcde_log("analyze /nonexistent/run --no-plots");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find("/nonexistent/run/result.json: cannot open"), std::string::npos) << missing.output;

  const fs::path dir = synthetic_run("bad_input");
  std::ofstream(dir / "result.json") << "{\"seed\": 1,";
  Outcome out = mpcde_log("analyze " + dir.string() + " --no-plots");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find((dir / "result.json").string() + ": not valid JSON"), std::string::npos) << out.output;

  std::ofstream(dir / "result.json") << R"({"seed": 1, "sim_time_s": 4, "success": false, "drones": [], "collisions": []})";
  out = mpcde_log("analyze " + dir.string() + " --no-plots");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find("no scenario_file (written by an older mpcde): give --scenario FILE"), std::string::npos)
      << out.output;
  // --scenario stands in for the missing key.
  EXPECT_EQ(mpcde_log("analyze " + dir.string() + " --no-plots --scenario " + (dir / "scenario.yaml").string())
                .exit_code, 0);

  std::ofstream(dir / "result.json") << R"({"seed": "one", "sim_time_s": 4})";
  out = mpcde_log("analyze " + dir.string() + " --no-plots");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find("key 'seed' has the wrong type (string)"), std::string::npos) << out.output;

  const fs::path other = synthetic_run("bad_input_drone", true);
  out = mpcde_log("analyze " + other.string() + " --no-plots");
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find("drone 3 is not in scenario"), std::string::npos) << out.output;
}

TEST(AnalysisPlots, TopViewAndDistanceYawArePngs) {
  const fs::path dir = synthetic_run("plots");
  const Outcome out = mpcde_log("analyze " + dir.string() + " --out " + (dir / "plots").string());
  ASSERT_EQ(out.exit_code, 0) << out.output;
  for (const char* png : {"top_view.png", "distance_yaw.png"}) {
    EXPECT_TRUE(is_png(dir / "plots" / png)) << png;
    EXPECT_NE(out.output.find("wrote " + (dir / "plots" / png).string()), std::string::npos) << out.output;
  }
}

TEST(AnalysisVideo, RendersAnMp4OrSaysFfmpegIsMissing) {
  const fs::path dir = synthetic_run("video");
  Outcome out = mpcde_log("video " + dir.string());
  ASSERT_EQ(out.exit_code, 0) << out.output;
  const std::string mp4 = read_text(dir / "run.mp4");
  EXPECT_GT(mp4.size(), 2000u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp");  // an ISO media file
  out = run_command("PATH=/nonexistent " + std::string(MPCDE_LOG_BIN) + " video " + dir.string());
  EXPECT_EQ(out.exit_code, 1);
  EXPECT_NE(out.output.find("ffmpeg not found on PATH"), std::string::npos) << out.output;
}

TEST(AnalysisBars, GroupsMethodsBySpeedAndNamesBadTables) {
  const fs::path dir = fresh_dir("bars");
  std::ofstream(dir / "table.csv") << "variant,runs,success_rate,drones_arrived_rate,runs_with_collision\n"
                                      "mpcde_v1.0,10,0.900,0.95,1\n"
                                      "noyaw_v1.0,10,0.600,0.80,4\n"
                                      "mpcde_v2.0,10,0.800,0.90,2\n"
                                      "noyaw_v2.0,10,0.300,0.70,7\n"
                                      "scripted,4,0.000,0.00,4\n";
  std::ofstream(dir / "more.csv") << "variant,runs,success_rate\nmpcde_v1.0,10,0.500\n";
  const fs::path png = dir / "bars.png";
  Outcome out = mpcde_log("bars " + (dir / "table.csv").string() + " " + (dir / "more.csv").string() +
                          " --out " + png.string() + " --title 'Fig. 6'");
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_TRUE(is_png(png));
  EXPECT_NE(out.output.find("noyaw_v2.0: 30% of 10 runs (group 2.0 m/s, method noyaw)"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("mpcde_v1.0: 70% of 20 runs (group 1.0 m/s, method mpcde)"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("scripted: 0% of 4 runs\n"), std::string::npos) << out.output;

  std::ofstream(dir / "bad.csv") << "variant,runs,success_rate\nmpcde_v1.0,10,0.5\nnoyaw_v1.0,ten,0.5\n";
  out = mpcde_log("bars " + (dir / "bad.csv").string() + " --out " + png.string());
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find((dir / "bad.csv").string() + ":3: column runs: 'ten'"), std::string::npos) << out.output;
  out = mpcde_log("bars " + (dir / "none.csv").string() + " --out " + png.string());
  EXPECT_EQ(out.exit_code, 2);
  EXPECT_NE(out.output.find((dir / "none.csv").string() + ": cannot open"), std::string::npos) << out.output;
}

// A short real run through a forest with walls: S_obs recomputed from the log's truth agrees with
// what the simulator measured (to a few cells: the truth is logged at 50 Hz, the camera runs at
// 15 Hz, so most frames fall between samples).
TEST(AnalysisRealRun, RecomputedObservedAreaMatchesResult) {
  const fs::path dir = fresh_dir("real_run");
  const Outcome sim = run_command(std::string(MPCDE_BIN) + " run " + MPCDE_SCENARIO_DIR +
                            "/cross2.yaml --set duration_s=3 --out " + dir.string());
  ASSERT_EQ(sim.exit_code, 0) << sim.output;
  const Outcome out = mpcde_log("analyze " + dir.string() + " --no-plots");
  ASSERT_EQ(out.exit_code, 0) << out.output;
  const nlohmann::json result = nlohmann::json::parse(read_text(dir / "result.json"));
  const auto area = read_csv(dir / "observed_area.csv");
  ASSERT_EQ(area.size(), result["drones"].size());
  for (std::size_t i = 0; i < area.size(); ++i) {
    const double simulated = result["drones"][i]["observed_area_m2"].get<double>();
    EXPECT_GT(simulated, 5.0);
    EXPECT_NEAR(num(area[i], "observed_area_m2"), simulated, 0.05 + 0.002 * simulated) << "drone " << i + 1;
  }
}
