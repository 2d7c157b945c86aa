#include "mpcde/logs/log_dump.hpp"

#include "mpcde/odometry_t.hpp"
#include "mpcde/replan_request_t.hpp"
#include "mpcde/test_support/log.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

using namespace mpcde;
using namespace mpcde::logs;

namespace {

std::string write_log(const std::string& name) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  mpcde::testing::TestLog log(path);
  for (int i = 0; i < 3; ++i) {
    odometry_t odom{};
    odom.utime = 1000000 * i;
    odom.pose.position[0] = 0.5 * i;
    log.write(odom.utime, "D1/ODOMETRY", odom);
    log.write(odom.utime, "D2/ODOMETRY", odom);
  }
  replan_request_t request{};
  request.utime = 2500000;
  request.reasons = replan_request_t::REASON_NEIGHBOUR_CLOSE;
  request.nearest_neighbour_m = 0.75;
  log.write(request.utime, "D1/REPLAN_REQUEST", request);
  log.write_bytes(2600000, "D1/NOISE", {1, 2, 3});
  return path;
}

std::string dumped(const std::string& path, const DumpOptions& options, DumpSummary* summary = nullptr) {
  std::ostringstream out;
  const DumpSummary s = dump_log(path, options, out);
  if (summary) *summary = s;
  return out.str();
}

}  // namespace

TEST(LogDump, PrintsTheChosenChannelsFieldsAndTimes) {
  const std::string path = write_log("mpcde_dump.lcmlog");
  DumpOptions options;
  options.channels = {"D1/*"};
  options.fields = {FieldPattern::parse("pose.position[0]", "test"),
                    FieldPattern::parse("nearest_neighbour_m", "test")};
  options.from_s = 1.0;
  DumpSummary summary;
  EXPECT_EQ(dumped(path, options, &summary),
            "1.000 D1/ODOMETRY odometry_t pose.position[0]=0.5\n"
            "2.000 D1/ODOMETRY odometry_t pose.position[0]=1\n"
            "2.500 D1/REPLAN_REQUEST replan_request_t nearest_neighbour_m=0.75\n"
            "2.600 D1/NOISE (3 bytes, of no known type)\n");
  EXPECT_EQ(summary.printed, 4);
  EXPECT_EQ(summary.undecoded, 1);
  EXPECT_EQ(summary.damage, "");
}

TEST(LogDump, EveryFieldByDefaultAndATruncatedLogSaysWhere) {
  const std::string path = write_log("mpcde_dump_cut.lcmlog");
  DumpOptions options;
  options.channels = {"*/REPLAN_REQUEST"};
  EXPECT_EQ(dumped(path, options),
            "2.500 D1/REPLAN_REQUEST replan_request_t utime=2500000 reasons=2 safety_margin_s=0 "
            "nearest_neighbour_m=0.75\n");
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 2);
  DumpSummary summary;
  const std::string text = dumped(path, options, &summary);
  EXPECT_NE(text.find("D1/REPLAN_REQUEST"), std::string::npos) << "the events before the damage";
  EXPECT_NE(summary.damage.find("truncated"), std::string::npos) << summary.damage;
}

TEST(LogDump, BareChannelNamesBoundsToTheMicrosecondAndWhatMatchedNothing) {
  const std::string path = (std::filesystem::temp_directory_path() / "mpcde_dump_bare.lcmlog").string();
  {
    mpcde::testing::TestLog log(path);
    odometry_t odom{};
    odom.utime = 100000;  // 100000 * 1e-6 < 0.1 in doubles: the bound must still take it
    log.write(odom.utime, "D1/ODOMETRY", odom);
    log.write(odom.utime, "D2/ODOMETRY", odom);
    log.write(odom.utime, "WORLD/WORLD_TRUTH_IMAGE", odom);
  }
  DumpOptions options;
  options.channels = {"ODOMETRY", "MISSION"};
  options.fields = {FieldPattern::parse("utime", "test"), FieldPattern::parse("tracks", "test")};
  options.from_s = 0.1;
  options.to_s = 0.1;
  DumpSummary summary;
  EXPECT_EQ(dumped(path, options, &summary),
            "0.100 D1/ODOMETRY odometry_t utime=100000\n"
            "0.100 D2/ODOMETRY odometry_t utime=100000\n");
  EXPECT_EQ(summary.unused, (std::vector<std::string>{"--channel 'MISSION'", "--field 'tracks'"}));
  // Every field by default, up to the cap.
  DumpOptions capped;
  capped.channels = {"D1/*"};
  capped.max_fields = 2;
  EXPECT_EQ(dumped(path, capped),
            "0.100 D1/ODOMETRY odometry_t utime=100000 pose.position[0]=0 ... (21 more: choose with "
            "--field)\n");
}
