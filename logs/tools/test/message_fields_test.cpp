#include "mpcde/logs/message_fields.hpp"

#include "mpcde/mission_v3_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/track_list_t.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace mpcde;
using namespace mpcde::logs;

namespace {

template <class Msg>
std::vector<uint8_t> encode(const Msg& msg) {
  std::vector<uint8_t> bytes(std::size_t(msg.getEncodedSize()));
  msg.encode(bytes.data(), 0, int(bytes.size()));
  return bytes;
}

std::map<std::string, FieldValue> by_path(const Fields& fields) {
  std::map<std::string, FieldValue> m;
  for (const Field& f : fields) m.emplace(f.path, f.value);
  return m;
}

}  // namespace

TEST(MessageFields, TrackListFlattensToIndexedPaths) {
  track_list_t msg{};
  msg.utime = 1234567;
  std::vector<track_t> tracks(2);
  tracks[1].id = 7;
  tracks[1].position[2] = 1.25;
  tracks[1].covariance[35] = 0.5;
  set_array(msg.tracks, msg.num_tracks, tracks);

  const std::vector<uint8_t> bytes = encode(msg);
  const MessageType* type = find_type(bytes);
  ASSERT_NE(type, nullptr);
  EXPECT_EQ(type->name, "track_list_t");
  const auto fields = type->flatten(bytes);
  ASSERT_TRUE(fields);
  const auto m = by_path(*fields);
  EXPECT_EQ(std::get<int64_t>(m.at("utime")), 1234567);
  EXPECT_EQ(std::get<int64_t>(m.at("num_tracks")), 2);
  EXPECT_EQ(std::get<int64_t>(m.at("tracks[1].id")), 7);
  EXPECT_EQ(std::get<double>(m.at("tracks[1].position[2]")), 1.25);
  EXPECT_EQ(std::get<double>(m.at("tracks[1].covariance[35]")), 0.5);
  EXPECT_FALSE(m.count("tracks[2].id"));
  // 2 top-level fields and 3 + 3 + 36 + 4 per track.
  EXPECT_EQ(fields->size(), 2u + 2u * 46u);
}

TEST(MessageFields, NestedStructsAndTwoDimensionalArrays) {
  polynomial_trajectory_t msg{};
  trajectory_piece_t piece{};
  piece.duration_s = 0.5;
  piece.coefficients[2][5] = -3.0;
  set_array(msg.pieces, msg.num_pieces, std::vector<trajectory_piece_t>{piece});
  const auto bytes = encode(msg);
  const auto m = by_path(*find_type(bytes)->flatten(bytes));
  EXPECT_EQ(std::get<double>(m.at("pieces[0].duration_s")), 0.5);
  EXPECT_EQ(std::get<double>(m.at("pieces[0].coefficients[2][5]")), -3.0);
}

TEST(MessageFields, UnknownTypesAndDamagedMessagesAreNotDecoded) {
  std::vector<uint8_t> unknown = encode(odometry_t{});
  unknown[0] ^= 0xff;  // a fingerprint no type of lcmtypes/ has
  EXPECT_EQ(find_type(unknown), nullptr);
  EXPECT_EQ(find_type({1, 2, 3}), nullptr);
  EXPECT_FALSE(fingerprint_of({1, 2, 3}));

  track_list_t msg{};
  set_array(msg.tracks, msg.num_tracks, std::vector<track_t>(1));
  auto bytes = encode(msg);
  bytes.resize(bytes.size() - 4);  // truncated: the type is known, the message does not decode
  ASSERT_NE(find_type(bytes), nullptr);
  EXPECT_FALSE(find_type(bytes)->flatten(bytes));
}

TEST(MessageFields, EveryTypeOfTheBusesIsKnown) {
  odometry_t odom{};
  odom.utime = 5;
  odom.pose.position[1] = -2.5;
  const auto bytes = encode(odom);
  ASSERT_NE(find_type(bytes), nullptr);
  EXPECT_EQ(find_type(bytes)->name, "odometry_t");
  const auto m = by_path(*find_type(bytes)->flatten(bytes));
  EXPECT_EQ(std::get<double>(m.at("pose.position[1]")), -2.5);
  EXPECT_EQ(find_type(encode(mission_v3_t{}))->name, "mission_v3_t");
  EXPECT_EQ(find_type(encode(procman_order_t{}))->name, "procman_order_t");
}

TEST(MessageFields, PatternsMatchEveryIndexUnlessOneIsGiven) {
  const FieldPattern p = FieldPattern::parse("tracks.position", "test");
  EXPECT_TRUE(p.matches("tracks[3].position[0]"));
  EXPECT_FALSE(p.matches("tracks[3].velocity[0]"));
  EXPECT_FALSE(p.matches("tracks"));
  EXPECT_TRUE(FieldPattern::parse("tracks", "test").matches("tracks[0].id"));
  EXPECT_TRUE(FieldPattern::parse("tracks[3]", "test").matches("tracks[3].id"));
  EXPECT_FALSE(FieldPattern::parse("tracks[3]", "test").matches("tracks[30].id"));
  EXPECT_FALSE(FieldPattern::parse("track", "test").matches("tracks[0].id"));
  EXPECT_TRUE(FieldPattern::parse("*", "test").matches("utime"));
  EXPECT_TRUE(FieldPattern::parse("*", "test").matches("tracks[0].covariance[35]"));
}

TEST(MessageFields, APatternThatIsNoPathIsAnErrorNamingItsSource) {
  try {
    FieldPattern::parse("tracks..id", "--field 'tracks..id'");
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--field 'tracks..id': 'tracks..id' is not a field path"),
              std::string::npos)
        << e.what();
  }
}

TEST(MessageFields, TextIsTheShortestExactForm) {
  EXPECT_EQ(to_text(FieldValue{0.1}), "0.1");
  EXPECT_EQ(to_text(FieldValue{0.1 + 0.2}), "0.30000000000000004");
  EXPECT_EQ(to_text(FieldValue{int64_t(-42)}), "-42");
  EXPECT_EQ(to_text(FieldValue{std::string("tracker")}), "\"tracker\"");
  EXPECT_EQ(to_text(FieldValue{std::nan("")}), "nan");
}
