#include "mpcde/procman/command_log.hpp"

#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <regex>
#include <sstream>

using namespace mpcde::procman;
using Strings = std::vector<std::string>;

TEST(procman_log, SplitsAStreamIntoLinesAcrossReads) {
  LineSplitter lines;
  EXPECT_EQ(lines.feed("he"), Strings{});
  EXPECT_EQ(lines.feed("llo\nwor"), Strings{"hello"});
  EXPECT_EQ(lines.feed("ld\n\nlast"), (Strings{"world", ""}));
  EXPECT_EQ(lines.finish(), "last");
  EXPECT_EQ(lines.finish(), std::nullopt);
}

TEST(procman_log, CutsLinesThatNeverEnd) {
  LineSplitter lines;
  const auto out = lines.feed(std::string(LineSplitter::kMaxLineBytes + 5, 'x'));
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].size(), LineSplitter::kMaxLineBytes);
  EXPECT_EQ(lines.finish(), "xxxxx");
}

TEST(procman_log, TimestampsAreIso8601UtcWithMilliseconds) {
  const auto t = std::chrono::system_clock::time_point(std::chrono::milliseconds(1797156000123LL));
  EXPECT_EQ(iso8601_utc_ms(t), "2026-12-13T10:00:00.123Z");
  EXPECT_EQ(iso8601_utc_ms(t + std::chrono::milliseconds(877)), "2026-12-13T10:00:01.000Z");
}

TEST(procman_log, AppendsTimeStampedLinesWithTheirStream) {
  const std::string path = testing::TempDir() + "procman_log_test_" + std::to_string(getpid()) + ".log";
  {
    CommandLog log(path);
    log.write_line("stdout", "hello");
  }
  CommandLog(path).write_line("deputy", "exited with code 0");  // appends: restarts keep history
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::remove(path.c_str());
  const std::string stamp = R"(\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\.\d{3}Z)";
  EXPECT_TRUE(std::regex_match(text.str(), std::regex(stamp + " stdout hello\n" + stamp +
                                                       " deputy exited with code 0\n")))
      << text.str();
}

TEST(procman_log, UnwritableLogNamesItsPath) {
  try {
    CommandLog log("/nonexistent/dir/a.log");
    FAIL() << "opened a log in a missing folder";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/a.log: cannot open the log file: No such file or directory");
  }
}
