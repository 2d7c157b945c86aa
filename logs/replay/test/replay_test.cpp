#include "mpcde/replay/replay.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/logs/log_reader.hpp"
#include "mpcde/module_status_t.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/track_list_t.hpp"

#include "mpcde/test_support/log.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

using namespace mpcde;
using namespace mpcde::replay;

namespace {

constexpr int64_t kFrameUs = 40000;

// NAME prefixed with the test's: ctest runs the test cases as parallel processes.
std::string temp(const std::string& name) {
  const std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
  return (std::filesystem::temp_directory_path() / (test + "_" + name)).string();
}

// Detections of one neighbour at x = 2 m, every 40 ms, on CHANNEL (for each frame), plus the
// same frames on OTHER_CHANNEL with the neighbour elsewhere (another drone's, not to be fed).
std::string write_detections(const std::string& name, const std::string& channel,
                             const std::string& other_channel, int frames) {
  const std::string path = temp(name);
  mpcde::testing::TestLog log(path);
  auto write = [&](const std::string& ch, int64_t utime, double x) {
    detection_t d{};
    d.score = 0.9f;
    d.position[0] = x;
    for (int a = 0; a < 3; ++a) d.position_covariance[4 * a] = 0.01;
    detection_list_t msg{};
    msg.utime = utime;
    msg.camera_pose = make_pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
    set_array(msg.detections, msg.num_detections, std::vector<detection_t>{d});
    log.write(utime, ch, msg);
  };
  for (int k = 1; k <= frames; ++k) {
    write(channel, k * kFrameUs, 2.0);
    if (!other_channel.empty()) write(other_channel, k * kFrameUs, -5.0);
  }
  return path;
}

std::vector<logs::LogEvent> read_all(const std::string& path) {
  logs::LogReader reader(path);
  std::vector<logs::LogEvent> events;
  while (auto e = reader.next()) events.push_back(*e);
  EXPECT_EQ(reader.problem(), "");
  return events;
}

ReplayRequest tracker_request(const std::string& input, const std::string& output) {
  ReplayRequest r;
  r.module = "tracker";
  r.drone_id = 2;
  r.input_path = input;
  r.output_path = output;
  return r;
}

}  // namespace

TEST(Replay, ChannelsComeFromTheRegistry) {
  EXPECT_EQ(input_channels("tracker"), (std::vector<std::string>{"DETECTIONS"}));
  EXPECT_EQ(input_channels("flight_bridge"),
            (std::vector<std::string>{"ODOMETRY", "YAW_PLAN", "TRAJECTORY", "STATUS_TRAJ_OPTIMIZER"}));
  // "traj_optimizer (baselines)" lists it too.
  const auto traj = input_channels("traj_optimizer");
  EXPECT_NE(std::find(traj.begin(), traj.end(), "SWARM_TRAJECTORY_IN"), traj.end());
  EXPECT_EQ(output_channels("yaw_planner"),
            (std::vector<std::string>{"YAW_PLAN", "REPLAN_REQUEST", "STATUS_YAW_PLANNER"}));
}

TEST(Replay, FeedsTheDronesChannelsAndRecordsEveryOutputAtModuleTime) {
  const std::string out = temp("mpcde_replay_out.lcmlog");
  const auto result = replay_module(tracker_request(
      write_detections("mpcde_replay_in.lcmlog", "D2/DETECTIONS", "D1/DETECTIONS", 10), out));
  EXPECT_EQ(result.inputs, 10) << "drone 1's detections are not drone 2's input";
  EXPECT_EQ(result.inputs_by_channel,
            (std::map<std::string, int64_t>{{"DETECTIONS", 10}}));
  EXPECT_EQ(result.damage, "");
  const auto events = read_all(out);
  ASSERT_EQ(int64_t(events.size()), result.outputs);
  int tracks = 0, status = 0;
  for (const auto& e : events) {
    if (e.channel == "TRACKS") {
      ++tracks;
      track_list_t msg;
      ASSERT_GT(msg.decode(e.data.data(), 0, int(e.data.size())), 0);
      EXPECT_EQ(e.utime, msg.utime) << "stamped with module time: the input's utime";
      for (const track_t& t : msg.tracks) EXPECT_NEAR(t.position[0], 2.0, 0.1);
    } else {
      EXPECT_EQ(e.channel, "STATUS_TRACKER");
      module_status_t s;
      ASSERT_GT(s.decode(e.data.data(), 0, int(e.data.size())), 0);
      EXPECT_EQ(s.drone_id, 2);
      ++status;
    }
  }
  EXPECT_EQ(tracks, 10);
  EXPECT_EQ(status, 1);
}

TEST(Replay, AnUnprefixedLogReplaysTheSame) {
  const std::string a = temp("mpcde_replay_a.lcmlog"), b = temp("mpcde_replay_b.lcmlog");
  replay_module(tracker_request(write_detections("mpcde_replay_in.lcmlog", "D2/DETECTIONS", "", 10), a));
  replay_module(tracker_request(write_detections("mpcde_replay_bare.lcmlog", "DETECTIONS", "", 10), b));
  const auto ea = read_all(a), eb = read_all(b);
  ASSERT_EQ(ea.size(), eb.size());
  for (std::size_t i = 0; i < ea.size(); ++i) {
    EXPECT_EQ(ea[i].channel, eb[i].channel);
    EXPECT_EQ(ea[i].utime, eb[i].utime);
    EXPECT_EQ(ea[i].data, eb[i].data);
  }
}

TEST(Replay, ParametersChangeTheReplayedBehaviour) {
  const std::string input = write_detections("mpcde_replay_in.lcmlog", "D2/DETECTIONS", "", 3);
  const std::string out = temp("mpcde_replay_out.lcmlog");
  auto count_tracks = [&](std::vector<std::string> overrides) {
    ReplayRequest r = tracker_request(input, out);
    r.overrides = std::move(overrides);
    replay_module(r);
    int active = 0;
    for (const auto& e : read_all(out)) {
      track_list_t msg;
      if (e.channel != "TRACKS" || msg.decode(e.data.data(), 0, int(e.data.size())) < 0) continue;
      for (const track_t& t : msg.tracks) active += t.status == track_t::STATUS_ACTIVE;
    }
    return active;
  };
  EXPECT_EQ(count_tracks({}), 0) << "3 hits do not confirm a track by default (4 needed)";
  EXPECT_EQ(count_tracks({"confirm_hits=1"}), 3);
}

TEST(Replay, BadInputIsAnErrorNamingWhatAndWhere) {
  const std::string input = write_detections("mpcde_replay_in.lcmlog", "D2/DETECTIONS", "", 3);
  const std::string out = temp("mpcde_replay_bad_out.lcmlog");
  auto message = [&](ReplayRequest r) -> std::string {
    try {
      replay_module(r);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "(accepted)";
  };
  ReplayRequest r = tracker_request(input, out);
  r.module = "tracer";
  EXPECT_EQ(message(r),
            "--module: unknown module 'tracer' (pilot mpcde has: depth_mapper, detector, tracker, "
            "yaw_planner, traj_optimizer, flight_bridge)");
  r = tracker_request(input, out);
  r.overrides = {"confirm_hitz=2"};
  EXPECT_NE(message(r).find("--set confirm_hitz=2: key 'confirm_hitz': unknown parameter of tracker"),
            std::string::npos)
      << message(r);
  r = tracker_request("/nonexistent.lcmlog", out);
  EXPECT_EQ(message(r), "/nonexistent.lcmlog: cannot open the log");
  r = tracker_request(input, input);
  EXPECT_NE(message(r).find("is the input log too"), std::string::npos);

  std::filesystem::remove(out);
  r = tracker_request(input, out);
  r.drone_id = 3;
  EXPECT_EQ(message(r), input + ": no events on D3/DETECTIONS (drones in the log: 2)"
                                ", the inputs of tracker");
  EXPECT_FALSE(std::filesystem::exists(out)) << "no output pretends to be a replay";
}

TEST(Replay, ADamagedLogReplaysUpToTheDamage) {
  const std::string input = write_detections("mpcde_replay_cut.lcmlog", "D2/DETECTIONS", "", 10);
  std::filesystem::resize_file(input, std::filesystem::file_size(input) - 10);
  const auto result = replay_module(tracker_request(input, temp("mpcde_replay_out.lcmlog")));
  EXPECT_EQ(result.inputs, 9);
  EXPECT_NE(result.damage.find(input + ": truncated event 'D2/DETECTIONS'"), std::string::npos)
      << result.damage;
}

TEST(Replay, CutKeepsTheModulesChannelsOfOneDroneForAWhile) {
  const std::string input =
      write_detections("mpcde_replay_in.lcmlog", "D2/DETECTIONS", "D1/DETECTIONS", 10);
  CutRequest c;
  c.modules = {"tracker"};
  c.drone_id = 2;
  c.until_s = 0.2;  // the first event is at 40 ms: the frames before 240 ms
  c.input_path = input;
  c.output_path = temp("mpcde_replay_cut_out.lcmlog");
  EXPECT_EQ(cut(c).events, 5);
  for (const auto& e : read_all(c.output_path)) EXPECT_EQ(e.channel, "D2/DETECTIONS");

  c.modules = {"flight_bridge"};
  EXPECT_THROW(cut(c), ReplayError);
  c.modules = {"nobody"};
  EXPECT_THROW(cut(c), ReplayError);
}
