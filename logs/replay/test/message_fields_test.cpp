#include "mpcde/replay/message_fields.hpp"

#include "mpcde/odometry_t.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/track_list_t.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

using namespace mpcde;
using namespace mpcde::replay;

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
  odometry_t odom{};  // an input type: no describe(), so it is compared byte by byte
  EXPECT_EQ(find_type(encode(odom)), nullptr);
  EXPECT_EQ(find_type({1, 2, 3}), nullptr);
  EXPECT_FALSE(fingerprint_of({1, 2, 3}));

  track_list_t msg{};
  set_array(msg.tracks, msg.num_tracks, std::vector<track_t>(1));
  auto bytes = encode(msg);
  bytes.resize(bytes.size() - 4);  // truncated: the type is known, the message does not decode
  ASSERT_NE(find_type(bytes), nullptr);
  EXPECT_FALSE(find_type(bytes)->flatten(bytes));
}

TEST(MessageFields, TextIsTheShortestExactForm) {
  EXPECT_EQ(to_text(FieldValue{0.1}), "0.1");
  EXPECT_EQ(to_text(FieldValue{0.1 + 0.2}), "0.30000000000000004");
  EXPECT_EQ(to_text(FieldValue{int64_t(-42)}), "-42");
  EXPECT_EQ(to_text(FieldValue{std::string("tracker")}), "\"tracker\"");
  EXPECT_EQ(to_text(FieldValue{std::nan("")}), "nan");
}
