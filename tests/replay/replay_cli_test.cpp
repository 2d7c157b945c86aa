// The `mpcde-replay` command's contract: exit codes, and bad input reported with what and where.
#include "mpcde/test_support/command.hpp"

#include <gtest/gtest.h>

#include <filesystem>

namespace {

namespace fs = std::filesystem;

using Outcome = mpcde::testing::CommandOutcome;

Outcome replay(const std::string& args) {
  return mpcde::testing::run_command(std::string(MPCDE_REPLAY_BIN) + " " + args);
}

const std::string kData = MPCDE_REPLAY_DATA;
const std::string kReferences = MPCDE_REPLAY_REFERENCES;

std::string temp(const std::string& name) { return (fs::temp_directory_path() / name).string(); }

// A copy of PATH without its last BYTES bytes: a log cut off in the middle of its last event.
std::string truncated_copy(const std::string& path, const std::string& name, uintmax_t bytes) {
  const std::string copy = temp(name);
  fs::copy_file(path, copy, fs::copy_options::overwrite_existing);
  fs::resize_file(copy, fs::file_size(copy) - bytes);
  return copy;
}

bool has(const Outcome& o, const std::string& text) {
  return o.output.find(text) != std::string::npos;
}

}  // namespace

TEST(ReplayCli, DiffExitsZeroWhenEqualAndOneWhenDifferent) {
  const std::string tracker = kReferences + "/tracker.lcmlog";
  Outcome o = replay("diff " + tracker + " " + tracker);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_TRUE(has(o, "TRACKS (track_list_t):")) << o.output;
  EXPECT_TRUE(has(o, "equal: 2 channels")) << o.output;

  // Options may come first: each takes one value.
  o = replay("diff --ignore STATUS_TRACKER --tolerance tracks=1e-9 " + tracker + " " + tracker);
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_TRUE(has(o, "equal: 1 channel")) << o.output;

  o = replay("diff " + tracker + " " + kReferences + "/flight_bridge.lcmlog");
  EXPECT_EQ(o.exit_code, 1) << o.output;
  EXPECT_TRUE(has(o, "TRACKS (track_list_t): ")) << o.output;
  EXPECT_TRUE(has(o, " messages in the reference, 0 replayed: DIFFERENT")) << o.output;
  EXPECT_TRUE(has(o, "different: 4 of 4 channels")) << o.output;
}

TEST(ReplayCli, DiffOfBadInputExitsTwoNamingIt) {
  const std::string tracker = kReferences + "/tracker.lcmlog";
  Outcome o = replay("diff /nonexistent/ref.lcmlog " + tracker);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "mpcde-replay: /nonexistent/ref.lcmlog: cannot open the log")) << o.output;

  const std::string damaged = truncated_copy(tracker, "mpcde_replay_cli_damaged.lcmlog", 7);
  o = replay("diff " + tracker + " " + damaged);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, damaged + ": truncated event ")) << o.output;
  EXPECT_TRUE(has(o, " at byte ")) << o.output;

  o = replay("diff " + tracker + " " + tracker + " --tolerance tracks.position=tiny");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--tolerance 'tracks.position=tiny': 'tiny' is not a finite, non-negative "
                     "number"))
      << o.output;

  o = replay("diff " + tracker + " " + tracker + " --tolerance 1e-9");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--tolerance '1e-9': expected FIELD=ABS")) << o.output;

  o = replay("diff " + tracker + " " + tracker + " --ignore TRAKS.utime");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--ignore 'TRAKS.utime': unknown channel 'TRAKS'")) << o.output;

  o = replay("diff " + tracker);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_TRUE(has(o, "replayed is required")) << o.output;
}

TEST(ReplayCli, RunOfBadInputExitsTwoNamingIt) {
  const std::string input = kData + "/tracker.lcmlog";
  const std::string out = temp("mpcde_replay_cli_out.lcmlog");
  const std::string common = " --log " + input + " --drone 2 --out " + out;

  Outcome o = replay("run --module tracer" + common);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--module: unknown module 'tracer' (pilot mpcde has: depth_mapper, detector, "
                     "tracker, yaw_planner, traj_optimizer, flight_bridge)"))
      << o.output;

  o = replay("run --module tracker" + common + " --set confirm_hits=many");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--set confirm_hits=many: key 'confirm_hits'")) << o.output;

  o = replay("run --module tracker" + common + " --set no_such_parameter=1");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "key 'no_such_parameter': unknown parameter of tracker")) << o.output;

  o = replay("run --module tracker --log /nonexistent.lcmlog --drone 2 --out " + out);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "/nonexistent.lcmlog: cannot open the log")) << o.output;

  o = replay("run --module tracker --log " + input + " --drone 5 --out " + out);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, input + ": no events on D5/DETECTIONS (drones in the log: 2)"))
      << o.output;

  o = replay("run --module tracker --log " + input + " --drone 0 --out " + out);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--drone")) << o.output;
}

TEST(ReplayCli, RunOfADamagedLogReplaysUpToTheDamageAndExitsTwo) {
  const std::string damaged =
      truncated_copy(kData + "/tracker.lcmlog", "mpcde_replay_cli_cut.lcmlog", 11);
  const std::string out = temp("mpcde_replay_cli_partial.lcmlog");
  const Outcome o = replay("run --module tracker --log " + damaged + " --drone 2 --out " + out);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, damaged + ": truncated event ")) << o.output;
  EXPECT_TRUE(has(o, "(replayed up to there)")) << o.output;
  EXPECT_GT(fs::file_size(out), 0u) << "what was replayed is written";
}

TEST(ReplayCli, CutOfBadInputExitsTwoNamingIt) {
  const std::string input = kData + "/tracker.lcmlog";
  const std::string out = temp("mpcde_replay_cli_cut_out.lcmlog");
  Outcome o = replay("cut " + input + " --drone 2 --module tracker --until 0 --out " + out);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--until: must be a positive number of seconds")) << o.output;

  o = replay("cut " + input + " --drone 2 --module trackr --until 1 --out " + out);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(has(o, "--module: unknown module 'trackr'")) << o.output;
}
