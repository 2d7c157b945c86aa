#include "mpcde/eval/log_replay.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/world_truth_t.hpp"

#include "mpcde/test_support/log.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <random>

using namespace mpcde;
using namespace mpcde::tracker;

namespace {

namespace fs = std::filesystem;

constexpr int64_t kTruthUs = 10000;      // 100 Hz, as the simulator publishes it
constexpr int64_t kDetectionUs = 40000;  // 25 Hz
constexpr double kNoiseStdM = 0.1;       // per axis

const std::vector<SpeedBin> kBins = {
    {"low", 0, 0.8}, {"between", 0.8, 1.5}, {"high", 1.5, 1e9}, {"all", 0, 1e9}};
enum { kLow, kBetween, kHigh, kAll };

struct State {
  Eigen::Vector3d position, velocity;
};
// The drones' true states at a time in seconds, by id.
using Flight = std::function<std::map<int, State>(double t)>;

// Drone 2 flies along +y at 0.5 m/s for 5 s, then at 2 m/s. Observer 1 flies beside it, 0.25 m
// away (closer than drones fly): many detections are nearer to the observer, which must never be
// taken for what it sees.
std::map<int, State> two_drones(double t) {
  const double y = t < 5 ? 0.5 * t : 2.5 + 2.0 * (t - 5);
  const Eigen::Vector3d velocity(0, t < 5 ? 0.5 : 2.0, 0);
  return {{1, {{2.75, y, 1.5}, velocity}}, {2, {{3, y, 1.5}, velocity}}};
}

Eigen::Vector3d drone_2(double t) { return two_drones(t).at(2).position; }

std::string temp_path(const std::string& name) {
  return (fs::temp_directory_path() / name).string();
}


world_truth_t truth_at(int64_t utime, const std::map<int, State>& drones) {
  world_truth_t msg{};
  msg.utime = utime;
  std::vector<drone_truth_t> all;
  for (const auto& [id, s] : drones) {
    drone_truth_t d{};
    d.id = id;
    d.pose = make_pose(s.position, Eigen::Quaterniond::Identity());
    for (int a = 0; a < 3; ++a) d.velocity[a] = s.velocity[a];
    all.push_back(d);
  }
  set_array(msg.drones, msg.num_drones, std::move(all));
  return msg;
}

detection_list_t detections_at(int64_t utime, const std::vector<Eigen::Vector3d>& positions) {
  detection_list_t msg{};
  msg.utime = utime;
  msg.camera_pose = make_pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  std::vector<detection_t> all;
  for (const Eigen::Vector3d& p : positions) {
    detection_t d{};
    d.score = 0.9f;
    for (int a = 0; a < 3; ++a) d.position[a] = p[a];
    for (int a = 0; a < 3; ++a) d.position_covariance[4 * a] = kNoiseStdM * kNoiseStdM;
    all.push_back(d);
  }
  set_array(msg.detections, msg.num_detections, std::move(all));
  return msg;
}

// DURATION_S of FLIGHT: truth at 100 Hz and drone 1's detections of SEEN(t) with Gaussian noise
// NOISE_M per axis at 25 Hz, each image 5 ms after a truth sample (so truth is interpolated).
std::string write_log(const std::string& name, const Flight& flight,
                      const std::function<Eigen::Vector3d(double)>& seen, double duration_s,
                      double noise_m, bool with_truth = true, bool with_detections = true) {
  const std::string path = temp_path(name);
  mpcde::testing::TestLog log(path);
  std::mt19937_64 rng(7);
  std::normal_distribution<> noise(0, noise_m);
  const int64_t end_us = int64_t(duration_s * 1e6);
  for (int64_t utime = 0; utime <= end_us; utime += kTruthUs) {
    if (with_truth) log.write(utime, "WORLD/WORLD_TRUTH", truth_at(utime, flight(utime * 1e-6)));
    const int64_t image_us = utime + 5000;
    if (with_detections && image_us % kDetectionUs == 5000 && image_us < end_us) {
      const Eigen::Vector3d error(noise(rng), noise(rng), noise(rng));
      log.write(image_us, "D1/DETECTIONS", detections_at(image_us, {seen(image_us * 1e-6) + error}));
    }
  }
  return path;
}

std::string write_two_drones(const std::string& name) {
  return write_log(name, two_drones, drone_2, 10, kNoiseStdM);
}

TrackerConfig plain_kf() {
  TrackerConfig config;
  config.filter.adaptive = false;
  return config;
}

}  // namespace

TEST(LogReplay, ScoresTracksOfNoisyDetectionsByTargetSpeed) {
  const LogReplay r = replay_logs({write_two_drones("mpcde_tracker_replay_two.lcmlog")},
                                  {TrackerConfig{}, plain_kf()}, kBins);
  EXPECT_EQ(r.logs_scored, 1);
  EXPECT_EQ(r.streams, 1);
  EXPECT_EQ(r.detection_lists, 250);
  EXPECT_EQ(r.lists_without_truth, 0);
  EXPECT_TRUE(r.damaged.empty());
  EXPECT_TRUE(r.unscored.empty());
  EXPECT_NEAR(r.flight_s, 10, 1e-9);

  // The detections' error is the noise put in: sqrt(3) sigma. 125 images at 0.5 m/s, 125 at 2.
  EXPECT_EQ(r.detections[kLow].samples(), 125);
  EXPECT_EQ(r.detections[kBetween].samples(), 0);
  EXPECT_EQ(r.detections[kHigh].samples(), 125);
  EXPECT_NEAR(r.detections[kAll].position_rmse(), std::sqrt(3.0) * kNoiseStdM, 0.015);
  EXPECT_EQ(r.false_detections, 0);

  const int confirm = TrackerConfig{}.confirm_hits;
  for (const FilterScore& f : r.filters) {
    // One track, on drone 2 from confirmation to the end, never switching.
    ASSERT_EQ(f.tracks.size(), 1u);
    EXPECT_EQ(f.tracks[0].observer, 1);
    EXPECT_EQ(f.tracks[0].target, 2);
    EXPECT_EQ(f.tracks[0].identity_switches, 0);
    EXPECT_EQ(f.false_tracks(), 0);
    EXPECT_EQ(f.bins[kLow].errors.samples(), 125 - (confirm - 1));
    EXPECT_EQ(f.bins[kBetween].errors.samples(), 0);
    EXPECT_EQ(f.bins[kBetween].tracks, 0);
    EXPECT_EQ(f.bins[kHigh].errors.samples(), 125);
    EXPECT_EQ(f.bins[kAll].errors.samples(), 250 - (confirm - 1));
    // No misses; the 0.975 gate refuses a few of the noisiest detections.
    EXPECT_LE(f.bins[kAll].updated_errors.samples(), f.bins[kAll].errors.samples());
    EXPECT_GT(f.bins[kAll].updated_errors.samples(), 0.95 * f.bins[kAll].errors.samples());
    EXPECT_EQ(f.bins[kAll].tracks, 1);
    EXPECT_EQ(f.bins[kAll].off_samples, 0);
    // Filtering smooths the noise, never below a fraction of it, and follows the velocity.
    const double rmse = f.bins[kAll].errors.position_rmse();
    EXPECT_LT(rmse, r.detections[kAll].position_rmse());
    EXPECT_GT(rmse, 0.3 * kNoiseStdM);
    EXPECT_LT(f.bins[kLow].errors.velocity_rmse(), 0.6);
    EXPECT_LT(f.bins[kHigh].errors.velocity_rmse(), 0.8);
  }
}

TEST(LogReplay, TakingOverAnotherDroneIsAnIdentitySwitch) {
  // Drones 2 and 3 fly side by side, 1.2 m apart; the detections follow drone 2 for 3 s, slide
  // over to drone 3 in 3 s, then follow drone 3 for 4 s.
  const auto flight = [](double t) {
    return std::map<int, State>{{1, {{0, -4, 1.5}, {0, 0, 0}}},
                                {2, {{t, 0, 1.5}, {1, 0, 0}}},
                                {3, {{t, 1.2, 1.5}, {1, 0, 0}}}};
  };
  const auto seen = [](double t) {
    return Eigen::Vector3d(t, 1.2 * std::clamp((t - 3) / 3, 0.0, 1.0), 1.5);
  };
  const LogReplay r =
      replay_logs({write_log("mpcde_tracker_replay_takeover.lcmlog", flight, seen, 10, 0.02)},
                  {plain_kf()}, kBins);
  const FilterScore& f = r.filters[0];
  ASSERT_EQ(f.tracks.size(), 1u);
  EXPECT_EQ(f.tracks[0].target, 3);  // followed drone 3 longer
  EXPECT_EQ(f.tracks[0].identity_switches, 1);
  EXPECT_EQ(f.bins[kBetween].identity_switches, 1);
  EXPECT_EQ(f.bins[kLow].errors.samples(), 0);  // binned by the targets' speed, not the observer's
  EXPECT_EQ(f.bins[kAll].identity_switches, 1);
  // Past half way the track is nearer drone 3 before it follows it: off, not scored; scored
  // against the drone followed, the errors stay below half the drones' spacing.
  EXPECT_GT(f.bins[kAll].off_samples, 0);
  EXPECT_LT(f.bins[kAll].off_samples, 25);
  EXPECT_LT(f.bins[kAll].errors.position_rmse(), 0.6);
}

TEST(LogReplay, TruncatedLogIsScoredUpToTheDamageAndSaysSo) {
  const std::string path = write_two_drones("mpcde_tracker_replay_cut.lcmlog");
  fs::resize_file(path, fs::file_size(path) / 2 + 7);  // mid-event
  const LogReplay r = replay_logs({path}, {TrackerConfig{}}, kBins);
  ASSERT_EQ(r.damaged.size(), 1u);
  EXPECT_NE(r.damaged[0].find(path + ": truncated event"), std::string::npos) << r.damaged[0];
  EXPECT_EQ(r.logs_scored, 1);
  EXPECT_GT(r.detection_lists, 100);
  EXPECT_LT(r.detection_lists, 150);
  EXPECT_GT(r.filters[0].bins[kAll].errors.samples(), 100);
}

TEST(LogReplay, LogsWithoutDetectionsOrTruthAreListedNotScored) {
  const std::string no_truth = write_log("mpcde_tracker_replay_notruth.lcmlog", two_drones, drone_2,
                                         2, kNoiseStdM, false, true);
  const std::string no_detections = write_log("mpcde_tracker_replay_nodet.lcmlog", two_drones,
                                              drone_2, 2, kNoiseStdM, true, false);
  const std::string garbage = temp_path("mpcde_tracker_replay_garbage.lcmlog");
  { std::ofstream(garbage) << "not an LCM log, and long enough to look for a header in"; }
  const LogReplay r = replay_logs({no_truth, no_detections, garbage}, {TrackerConfig{}}, kBins);
  EXPECT_EQ(r.logs_scored, 0);
  ASSERT_EQ(r.unscored.size(), 3u);
  EXPECT_EQ(r.unscored[0], no_truth + ": no WORLD/WORLD_TRUTH");
  EXPECT_EQ(r.unscored[1], no_detections + ": no D<id>/DETECTIONS");
  ASSERT_EQ(r.damaged.size(), 1u);
  EXPECT_NE(r.damaged[0].find(garbage + ": no event sync word"), std::string::npos);
  EXPECT_THROW(
      replay_logs({temp_path("mpcde_tracker_replay_absent.lcmlog")}, {TrackerConfig{}}, kBins),
      std::runtime_error);
}

TEST(LogReplay, BadTruthMessagesAreSkippedAndListed) {
  const std::string path =
      write_log("mpcde_tracker_replay_badtruth.lcmlog", two_drones, drone_2, 2, kNoiseStdM);
  {
    mpcde::testing::TestLog log(path, "a");
    log.write_bytes(3000000, "WORLD/WORLD_TRUTH", std::vector<uint8_t>(40, 0xff));
    log.write(1000000, "WORLD/WORLD_TRUTH", truth_at(1000000, two_drones(1)));  // back in time
  }
  const LogReplay r = replay_logs({path}, {TrackerConfig{}}, kBins);
  ASSERT_EQ(r.damaged.size(), 1u);
  EXPECT_EQ(r.damaged[0], path + ": 2 WORLD/WORLD_TRUTH messages undecodable, not finite or not " +
                              "later than the one before, skipped");
  EXPECT_EQ(r.logs_scored, 1);
  EXPECT_EQ(r.lists_without_truth, 0);
  EXPECT_EQ(r.filters[0].bins[kAll].errors.samples(), 50 - (TrackerConfig{}.confirm_hits - 1));
}

TEST(ErrorAccumulator, RmseAndQuantilesOfThePositionError) {
  ErrorAccumulator e;
  EXPECT_TRUE(std::isnan(e.position_quantile(0.5)));
  for (double m : {5.0, 1.0, 4.0, 2.0, 3.0}) {
    e.add(Eigen::Vector3d(0, 0, m), Eigen::Vector3d(0, 2 * m, 0));
  }
  EXPECT_EQ(e.samples(), 5);
  EXPECT_DOUBLE_EQ(e.position_rmse(), std::sqrt(55.0 / 5));
  EXPECT_DOUBLE_EQ(e.velocity_rmse(), 2 * std::sqrt(55.0 / 5));
  EXPECT_EQ(e.position_quantile(0.5), 3.0);
  EXPECT_EQ(e.position_quantile(0.95), 5.0);
  EXPECT_EQ(e.position_quantile(0), 1.0);
}

TEST(FindRunLogs, SearchesDirectoriesAndNamesWhatIsMissing) {
  const fs::path root = fs::temp_directory_path() / "mpcde_tracker_replay_suite";
  fs::remove_all(root);
  fs::create_directories(root / "v1" / "seed2");
  fs::create_directories(root / "v1" / "seed1");
  fs::create_directories(root / "empty");
  for (const char* seed : {"seed1", "seed2"}) std::ofstream(root / "v1" / seed / "run.lcmlog");
  std::ofstream(root / "v1" / "seed1" / "result.json");
  const std::string seed1 = (root / "v1" / "seed1" / "run.lcmlog").string();
  const std::string seed2 = (root / "v1" / "seed2" / "run.lcmlog").string();

  EXPECT_EQ(find_run_logs({root.string()}), (std::vector<std::string>{seed1, seed2}));
  // A run folder, its log named again: each log once.
  EXPECT_EQ(find_run_logs({(root / "v1" / "seed2").string(), seed2}),
            (std::vector<std::string>{seed2}));

  const auto message = [](const std::string& path) {
    try {
      find_run_logs({path});
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message((root / "absent").string()),
            (root / "absent").string() + ": no such file or directory");
  EXPECT_EQ(message((root / "empty").string()),
            (root / "empty").string() + ": no run.lcmlog in it or below it");
}
