#include "mpcde/logs/log_reader.hpp"

#include "mpcde/test_support/log.hpp"

#include <gtest/gtest.h>

#include <filesystem>

using mpcde::logs::LogReader;

namespace {

std::string write_log(const std::string& name, int events) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  mpcde::testing::TestLog log(path);
  const std::vector<uint8_t> payload(100, 7);
  for (int i = 0; i < events; ++i) {
    log.write_bytes(1000 * i, i % 2 ? "D1/ODOMETRY" : "WORLD/WORLD_TRUTH", payload);
  }
  return path;
}

}  // namespace

TEST(LogReader, ReadsWhatLcmLogFileWrote) {
  LogReader reader(write_log("mpcde_log_ok.lcmlog", 10));
  int n = 0;
  while (auto e = reader.next()) {
    EXPECT_EQ(e->utime, 1000 * n);
    EXPECT_EQ(e->data.size(), 100u);
    ++n;
  }
  EXPECT_EQ(n, 10);
  EXPECT_EQ(reader.problem(), "");
}

TEST(LogReader, TruncatedLogKeepsEveryGoodEventAndSaysWhere) {
  const std::string path = write_log("mpcde_log_cut.lcmlog", 10);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 30);  // cuts into the last event's data
  LogReader reader(path);
  int n = 0;
  while (reader.next()) ++n;
  EXPECT_EQ(n, 9);
  // Events 0, 2, .., 8 are WORLD/WORLD_TRUTH, 1, 3, 5, 7 D1/ODOMETRY: header 28 + channel + 100.
  const int offset = 5 * (28 + 17 + 100) + 4 * (28 + 11 + 100);
  EXPECT_EQ(reader.problem(), path + ": truncated event 'D1/ODOMETRY' at byte " +
                                  std::to_string(offset) + " (after 9 good events)");
}

TEST(LogReader, GarbageIsReportedNotCrashedOn) {
  const std::string path = (std::filesystem::temp_directory_path() / "mpcde_log_garbage").string();
  { std::ofstream(path) << "this is not an LCM log at all, but it is long enough"; }
  LogReader reader(path);
  EXPECT_FALSE(reader.next());
  EXPECT_NE(reader.problem().find("no event sync word at byte 0"), std::string::npos);
  EXPECT_THROW(LogReader("/nonexistent.lcmlog"), std::runtime_error);
}

TEST(StripPrefix, SelectsOneBus) {
  EXPECT_EQ(*mpcde::logs::strip_prefix("D2/ODOMETRY", "D2"), "ODOMETRY");
  EXPECT_FALSE(mpcde::logs::strip_prefix("D21/ODOMETRY", "D2"));
  EXPECT_FALSE(mpcde::logs::strip_prefix("WORLD/WORLD_TRUTH", "D2"));
}
