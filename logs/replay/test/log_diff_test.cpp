#include "mpcde/replay/log_diff.hpp"

#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/module_status_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/track_list_t.hpp"

#include "mpcde/test_support/log.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

using namespace mpcde;
using namespace mpcde::replay;

namespace {

struct Entry {
  std::string channel;
  std::vector<uint8_t> bytes;
};

template <class Msg>
Entry entry(const std::string& channel, const Msg& msg) {
  std::vector<uint8_t> bytes(std::size_t(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, int(bytes.size()));
  return {channel, bytes};
}

// NAME is prefixed with the test's: ctest runs the test cases as parallel processes, and a
// file shared between them was overwritten under a test reading it.
std::string write_log(const std::string& name, const std::vector<Entry>& entries) {
  const std::string unique =
      std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" + name;
  const std::string path = (std::filesystem::temp_directory_path() / unique).string();
  mpcde::testing::TestLog log(path);
  int64_t n = 0;
  for (const Entry& e : entries) log.write_bytes(1000 * n++, e.channel, e.bytes);
  return path;
}

flight_setpoint_t setpoint(int64_t utime, double x) {
  flight_setpoint_t sp{};
  sp.utime = utime;
  sp.position[0] = x;
  return sp;
}

track_list_t tracks(int64_t utime, int count) {
  track_list_t msg{};
  msg.utime = utime;
  std::vector<track_t> list{std::size_t(count)};
  for (int i = 0; i < count; ++i) list[std::size_t(i)].id = i + 1;
  set_array(msg.tracks, msg.num_tracks, list);
  return msg;
}

// The reference of most tests: three setpoints and two track lists.
std::vector<Entry> reference_entries() {
  return {entry("SETPOINT", setpoint(20000, 1.0)), entry("TRACKS", tracks(20000, 1)),
          entry("SETPOINT", setpoint(40000, 1.5)), entry("TRACKS", tracks(40000, 2)),
          entry("SETPOINT", setpoint(60000, 2.0))};
}

DiffReport diff(const std::vector<Entry>& replayed, DiffOptions options = {}) {
  return diff_logs(write_log("mpcde_diff_ref.lcmlog", reference_entries()),
                   write_log("mpcde_diff_out.lcmlog", replayed), options);
}

std::string printed(const DiffReport& report) {
  std::ostringstream out;
  report.print(out);
  return out.str();
}

}  // namespace

TEST(LogDiff, IdenticalLogsAreEqual) {
  const DiffReport r = diff(reference_entries());
  EXPECT_TRUE(r.equal());
  EXPECT_EQ(r.total_differences, 0);
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_EQ(r.channels[0].channel, "SETPOINT");
  EXPECT_EQ(r.channels[0].type, "flight_setpoint_t");
  EXPECT_NE(printed(r).find("equal: 2 channels"), std::string::npos) << printed(r);
}

TEST(LogDiff, ReportsChannelMessageUtimeFieldAndBothValues) {
  auto out = reference_entries();
  out[2] = entry("SETPOINT", setpoint(40000, 1.5000001));
  const DiffReport r = diff(out);
  EXPECT_FALSE(r.equal());
  ASSERT_EQ(r.first.size(), 1u);
  const Difference& d = r.first[0];
  EXPECT_EQ(d.channel, "SETPOINT");
  EXPECT_EQ(d.index, 1);
  EXPECT_EQ(d.utime, 40000);
  EXPECT_EQ(d.field, "position[0]");
  EXPECT_EQ(d.reference, "1.5");
  EXPECT_EQ(d.replayed, "1.5000001");
  const std::string text = printed(r);
  EXPECT_NE(text.find("SETPOINT #1 (utime 40000) position[0]: reference 1.5, replayed 1.5000001"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("SETPOINT (flight_setpoint_t): 3 messages, 1 differ (the first: #1): DIFFERENT"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("TRACKS (track_list_t): 2 messages: equal"), std::string::npos) << text;
}

TEST(LogDiff, ToleranceAndIgnoreAcceptWhatTheyName) {
  auto out = reference_entries();
  out[2] = entry("SETPOINT", setpoint(40000, 1.5000001));

  DiffOptions loose;
  loose.tolerances.push_back(parse_tolerance("position=1e-6"));
  EXPECT_TRUE(diff(out, loose).equal());

  DiffOptions tight;
  tight.tolerances.push_back(parse_tolerance("position=1e-9"));
  EXPECT_FALSE(diff(out, tight).equal());

  DiffOptions other_field;
  other_field.tolerances.push_back(parse_tolerance("velocity=1"));
  EXPECT_FALSE(diff(out, other_field).equal());

  DiffOptions ignore_field;
  ignore_field.ignore.push_back(parse_ignore("SETPOINT.position[0]"));
  EXPECT_TRUE(diff(out, ignore_field).equal());

  DiffOptions ignore_other_index;
  ignore_other_index.ignore.push_back(parse_ignore("SETPOINT.position[1]"));
  EXPECT_FALSE(diff(out, ignore_other_index).equal());

  DiffOptions ignore_channel;
  ignore_channel.ignore.push_back(parse_ignore("SETPOINT"));
  const DiffReport r = diff(out, ignore_channel);
  EXPECT_TRUE(r.equal());
  EXPECT_EQ(r.channels.size(), 1u) << "an ignored channel is not compared";
}

TEST(LogDiff, MissingExtraMessagesAndArrayElementsAreDifferences) {
  auto out = reference_entries();
  out[3] = entry("TRACKS", tracks(40000, 1));  // one track fewer
  out.pop_back();                             // the last setpoint missing
  const DiffReport r = diff(out);
  EXPECT_FALSE(r.equal());
  bool count = false, absent = false;
  for (const Difference& d : r.first) {
    if (d.channel == "SETPOINT" && d.field == "(message count)") {
      count = true;
      EXPECT_EQ(d.reference, "3 messages");
      EXPECT_EQ(d.replayed, "2 messages");
      EXPECT_EQ(d.utime, 60000) << "the utime of the first unmatched message";
    }
    if (d.channel == "TRACKS" && d.field == "tracks[1].id") {
      absent = true;
      EXPECT_EQ(d.reference, "2");
      EXPECT_EQ(d.replayed, "(absent)");
    }
  }
  EXPECT_TRUE(count && absent) << printed(r);
}

TEST(LogDiff, AChannelOnlyOneLogHasIsADifference) {
  auto out = reference_entries();
  out.push_back(entry("STATUS_TRACKER", module_status_t{}));
  const DiffReport r = diff(out);
  EXPECT_FALSE(r.equal());
  EXPECT_NE(printed(r).find("STATUS_TRACKER (module_status_t): 0 messages in the reference, 1 replayed"),
            std::string::npos)
      << printed(r);

  DiffOptions only;
  only.channels = {"SETPOINT", "TRACKS"};
  EXPECT_TRUE(diff(out, only).equal());
}

TEST(LogDiff, UnknownTypesCompareByteByByte) {
  // A type of no lcmtypes/ file (another project's, on the same bus): its fingerprint altered.
  auto unknown = [](double vy) {
    odometry_t odom{};
    odom.utime = 5;
    odom.velocity[1] = vy;
    Entry e = entry("ODOMETRY", odom);
    e.bytes[0] ^= 0xff;
    return e;
  };
  const std::vector<Entry> ref = {unknown(0.0)};
  const DiffReport same = diff_logs(write_log("mpcde_diff_b1.lcmlog", ref),
                                    write_log("mpcde_diff_b2.lcmlog", ref), {});
  EXPECT_TRUE(same.equal());
  EXPECT_EQ(same.channels[0].type, "bytes");
  const DiffReport r = diff_logs(write_log("mpcde_diff_b1.lcmlog", ref),
                                 write_log("mpcde_diff_b2.lcmlog", {unknown(1.0)}), {});
  ASSERT_EQ(r.first.size(), 1u);
  // 8 fingerprint + 8 utime + 7 * 8 pose + 8 velocity[0]
  EXPECT_EQ(r.first[0].field, "(encoded message, first difference at byte 80)");
}

TEST(LogDiff, BothNanIsTheSameValue) {
  std::vector<Entry> ref = {entry("SETPOINT", setpoint(1, std::nan("")))};
  const DiffReport r = diff_logs(write_log("mpcde_diff_n1.lcmlog", ref),
                                 write_log("mpcde_diff_n2.lcmlog", ref), {});
  EXPECT_TRUE(r.equal());
}

TEST(LogDiff, OptionsThatMatchNothingAreNoted) {
  DiffOptions options;
  options.tolerances.push_back(parse_tolerance("positon=1"));
  options.ignore.push_back(parse_ignore("YAW_PLAN"));
  const DiffReport r = diff(reference_entries(), options);
  EXPECT_TRUE(r.equal());
  ASSERT_EQ(r.unused.size(), 2u);
  EXPECT_NE(printed(r).find("note: --tolerance positon=1 matched nothing"), std::string::npos);
}

TEST(LogDiff, BadLogsAreErrorsNamingFileAndPlace) {
  const std::string ref = write_log("mpcde_diff_ref.lcmlog", reference_entries());
  EXPECT_THROW(
      {
        try {
          diff_logs("/nonexistent/ref.lcmlog", ref, {});
        } catch (const DiffError& e) {
          EXPECT_STREQ(e.what(), "/nonexistent/ref.lcmlog: cannot open the log");
          throw;
        }
      },
      DiffError);
  const std::string damaged = write_log("mpcde_diff_damaged.lcmlog", reference_entries());
  std::filesystem::resize_file(damaged, std::filesystem::file_size(damaged) - 5);
  try {
    diff_logs(ref, damaged, {});
    FAIL() << "a damaged log must not compare";
  } catch (const DiffError& e) {
    EXPECT_NE(std::string(e.what()).find(damaged + ": truncated event 'SETPOINT' at byte"),
              std::string::npos)
        << e.what();
  }
}

TEST(LogDiff, MalformedOptionsAreErrorsNamingTheOption) {
  auto message = [](auto parse, const std::string& option) {
    try {
      parse(option);
    } catch (const DiffError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_EQ(message(parse_tolerance, "position"), "--tolerance 'position': expected FIELD=ABS");
  EXPECT_EQ(message(parse_tolerance, "position=abc"),
            "--tolerance 'position=abc': 'abc' is not a finite, non-negative number");
  EXPECT_EQ(message(parse_tolerance, "position=-1"),
            "--tolerance 'position=-1': '-1' is not a finite, non-negative number");
  EXPECT_EQ(message(parse_tolerance, "position=1e-3x"),
            "--tolerance 'position=1e-3x': '1e-3x' is not a finite, non-negative number");
  EXPECT_EQ(message(parse_tolerance, "position=nan"),
            "--tolerance 'position=nan': 'nan' is not a finite, non-negative number");
  EXPECT_NE(message(parse_tolerance, "=1").find("'' is not a field path"), std::string::npos);
  EXPECT_NE(message(parse_tolerance, "tracks[x].position=1").find("'tracks[x].position' is not a field path"),
            std::string::npos);
  EXPECT_EQ(message(parse_ignore, "TRAKS.utime"),
            "--ignore 'TRAKS.utime': unknown channel 'TRAKS' (not in the channel registry; see "
            "`mpcde channels`)");
  EXPECT_NE(message(parse_ignore, "TRACKS.tracks..id").find("is not a field path"),
            std::string::npos);
  EXPECT_EQ(message(parse_ignore, "D2/TRACKS.utime"), "(accepted)");
  EXPECT_EQ(message(parse_ignore, "STATUS_TRACKER.last_error"), "(accepted)");
  EXPECT_EQ(message(parse_ignore, "*.utime"), "(accepted)");
}
