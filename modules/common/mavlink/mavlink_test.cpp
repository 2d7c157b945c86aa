#include "mpcde/mavlink/frames.hpp"
#include "mpcde/mavlink/link.hpp"
#include "mpcde/mavlink/messages.hpp"

#include <gtest/gtest.h>

#include <pty.h>
#include <unistd.h>

#include <cmath>
#include <random>

namespace mpcde::mavlink {
namespace {

TEST(Crc, MatchesTheCatalogueCheckValueOfCrc16Mcrf4xx) {
  // The CRC catalogue's check value: the CRC of the ASCII digits "123456789".
  const std::string digits = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const uint8_t*>(digits.data()), digits.size()), 0x6F91);
}

Heartbeat sample_heartbeat() {
  Heartbeat hb;
  hb.custom_mode = px4_mode::custom_mode(px4_mode::kMainOffboard);
  hb.type = mav_type::kQuadrotor;
  hb.autopilot = mav_autopilot::kPx4;
  hb.base_mode = mav_mode_flag::kCustomModeEnabled | mav_mode_flag::kSafetyArmed;
  hb.system_status = mav_state::kActive;
  return hb;
}

TEST(Codec, AFrameHasTheSpecifiedLayout) {
  Encoder encoder(1, 1);
  const std::vector<uint8_t> bytes = encoder.encode(sample_heartbeat());
  ASSERT_EQ(bytes.size(), kHeaderLength + 9 + kChecksumLength);  // nothing trailing is zero
  EXPECT_EQ(bytes[0], 0xFD);
  EXPECT_EQ(bytes[1], 9);
  EXPECT_EQ(bytes[2], 0);
  EXPECT_EQ(bytes[5], 1);
  EXPECT_EQ(bytes[7], 0);  // message id 0, three bytes
  // custom_mode first, little-endian: offboard is main mode 6 in bits 16-23.
  EXPECT_EQ(bytes[10], 0);
  EXPECT_EQ(bytes[12], 6);
  EXPECT_EQ(bytes[14], mav_type::kQuadrotor);
  EXPECT_EQ(bytes[18], 3);  // mavlink_version
  uint16_t crc = crc16(bytes.data() + 1, bytes.size() - 3);
  crc = crc_accumulate(Heartbeat::kCrcExtra, crc);
  EXPECT_EQ(bytes[bytes.size() - 2], crc & 0xFF);
  EXPECT_EQ(bytes[bytes.size() - 1], crc >> 8);
}

TEST(Codec, TrailingZerosAreCutAndPaddedBackKeepingOneByte) {
  Encoder encoder(1, 1);
  CommandAck ack;
  ack.command = mav_cmd::kComponentArmDisarm;
  ack.result = mav_result::kAccepted;  // zero, and every extension after it
  std::vector<uint8_t> bytes = encoder.encode(ack);
  EXPECT_EQ(bytes[1], 2);  // command's two bytes; result and the extensions cut
  MessageParser parser;
  auto got = parser.feed(bytes.data(), bytes.size());
  ASSERT_EQ(got.size(), 1u);
  const auto& decoded = std::get<CommandAck>(got[0].message);
  EXPECT_EQ(decoded.command, mav_cmd::kComponentArmDisarm);
  EXPECT_EQ(decoded.result, mav_result::kAccepted);

  bytes = encoder.encode(ExtendedSysState{});  // all zero: one byte stays
  EXPECT_EQ(bytes[1], 1);
  EXPECT_EQ(parser.feed(bytes.data(), bytes.size()).size(), 1u);
}

TEST(Codec, EveryMessageRoundTrips) {
  Encoder encoder(7, 3);
  Odometry odom;
  odom.time_usec = 123456789012ULL;
  odom.x = 1.5f;
  odom.q = {0.5f, 0.5f, -0.5f, 0.5f};
  odom.pose_covariance[20] = 0.25f;
  odom.quality = -1;
  StatusText text;
  text.severity = mav_severity::kWarning;
  text.set_text("offboard refused");
  SetPositionTargetLocalNed sp;
  sp.x = 1, sp.y = -2, sp.z = -1.2f, sp.yaw = 0.5f, sp.type_mask = type_mask::kIgnoreYawRate;
  std::vector<uint8_t> stream;
  for (const Message& m : std::vector<Message>{odom, text, sp, sample_heartbeat()}) {
    const auto bytes = encoder.encode(m);
    stream.insert(stream.end(), bytes.begin(), bytes.end());
  }
  MessageParser parser;
  // Byte by byte, as a serial line delivers them.
  std::vector<MessageParser::Received> got;
  for (uint8_t b : stream) {
    for (auto& r : parser.feed(&b, 1)) got.push_back(std::move(r));
  }
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].system_id, 7);
  EXPECT_EQ(got[0].component_id, 3);
  const auto& o = std::get<Odometry>(got[0].message);
  EXPECT_EQ(o.time_usec, 123456789012ULL);
  EXPECT_EQ(o.x, 1.5f);
  EXPECT_EQ(o.q[2], -0.5f);
  EXPECT_EQ(o.pose_covariance[20], 0.25f);
  EXPECT_EQ(o.quality, -1);
  EXPECT_EQ(std::get<StatusText>(got[1].message).text_string(), "offboard refused");
  EXPECT_EQ(std::get<SetPositionTargetLocalNed>(got[2].message).z, -1.2f);
  EXPECT_EQ(std::get<Heartbeat>(got[3].message).custom_mode, sample_heartbeat().custom_mode);
  EXPECT_EQ(parser.counts().rejected(), 0);
}

TEST(Parser, CountsWhatItRefusesAndFindsTheNextFrame) {
  Encoder encoder(1, 1);
  const auto good = encoder.encode(sample_heartbeat());
  std::vector<uint8_t> stream = {0x00, 0x13, 0x37};  // garbage
  auto bad = encoder.encode(sample_heartbeat());
  bad[12] ^= 0x40;  // a flipped payload bit
  stream.insert(stream.end(), bad.begin(), bad.end());
  auto signed_frame = encoder.encode(sample_heartbeat());
  signed_frame[2] = kIncompatSigned;  // re-sign the checksum, add a 13-byte signature
  uint16_t crc = crc_accumulate(Heartbeat::kCrcExtra, crc16(signed_frame.data() + 1, signed_frame.size() - 3));
  signed_frame[signed_frame.size() - 2] = uint8_t(crc & 0xFF);
  signed_frame[signed_frame.size() - 1] = uint8_t(crc >> 8);
  signed_frame.insert(signed_frame.end(), kSignatureLength, 0xAB);
  stream.insert(stream.end(), signed_frame.begin(), signed_frame.end());
  const std::vector<uint8_t> v1 = {0xFE, 2, 0, 1, 1, 0, 0xAA, 0xBB, 0x12, 0x34};
  stream.insert(stream.end(), v1.begin(), v1.end());
  Frame unknown;
  unknown.message_id = 30;  // ATTITUDE: well formed, not decoded here
  unknown.payload = {1, 2, 3};
  const auto unknown_bytes = frame_bytes(unknown, 39);
  stream.insert(stream.end(), unknown_bytes.begin(), unknown_bytes.end());
  stream.insert(stream.end(), good.begin(), good.end());

  MessageParser parser;
  const auto got = parser.feed(stream.data(), stream.size());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(std::get<Heartbeat>(got[0].message).custom_mode, sample_heartbeat().custom_mode);
  EXPECT_EQ(parser.counts().bad_checksum, 1);
  EXPECT_EQ(parser.counts().signed_refused, 1);
  EXPECT_EQ(parser.counts().mavlink1, 1);
  EXPECT_EQ(parser.counts().unknown_message, 1);
  EXPECT_GE(parser.counts().garbage_bytes, 3);
}

TEST(Parser, SurvivesRandomBytes) {
  std::mt19937 rng(5);
  MessageParser parser;
  Encoder encoder(1, 1);
  for (int round = 0; round < 200; ++round) {
    std::vector<uint8_t> noise(1 + rng() % 300);
    for (auto& b : noise) b = uint8_t(rng() % 4 == 0 ? 0xFD : rng());
    parser.feed(noise.data(), noise.size());
  }
  // A good frame after a long enough quiet stretch of zeros still comes through.
  std::vector<uint8_t> zeros(300, 0);
  parser.feed(zeros.data(), zeros.size());
  const auto good = encoder.encode(sample_heartbeat());
  EXPECT_EQ(parser.feed(good.data(), good.size()).size(), 1u);
}

constexpr double kTol = 1e-12;

TEST(Frames, WorldIsNorthWestUpOverTheLocalOrigin) {
  // 1 m forward (north), 2 m left (west), 3 m up: NED (1, -2, -3).
  EXPECT_TRUE(ned_from_world({1, 2, 3}).isApprox(Eigen::Vector3d(1, -2, -3), kTol));
  EXPECT_TRUE(world_from_ned({1, -2, -3}).isApprox(Eigen::Vector3d(1, 2, 3), kTol));
  // A body rate about its up axis (turning left) is a negative rate about FRD's down axis.
  EXPECT_TRUE(frd_from_flu({0, 0, 0.5}).isApprox(Eigen::Vector3d(0, 0, -0.5), kTol));
  EXPECT_TRUE(flu_from_frd({0.1, 0.2, 0.3}).isApprox(Eigen::Vector3d(0.1, -0.2, -0.3), kTol));
  // Facing left in W (yaw +90 degrees) is facing west: NED yaw -90 degrees.
  EXPECT_NEAR(ned_yaw_from_world(M_PI / 2), -M_PI / 2, kTol);
  EXPECT_NEAR(world_yaw_from_ned(-M_PI / 2), M_PI / 2, kTol);
  EXPECT_NEAR(std::abs(ned_yaw_from_world(M_PI)), M_PI, kTol);
}

TEST(Frames, AttitudesAgreeWithTheVectorMaps) {
  std::mt19937 rng(11);
  std::normal_distribution<double> n;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q_wb = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Eigen::Vector3d v_b(n(rng), n(rng), n(rng));
    const Eigen::Quaterniond q_nf = ned_frd_from_world_body(q_wb);
    // A body vector turned into the world then mapped equals it mapped then turned.
    EXPECT_TRUE((q_nf * frd_from_flu(v_b)).isApprox(ned_from_world(q_wb * v_b), 1e-9));
    EXPECT_TRUE(world_body_from_ned_frd(q_nf).toRotationMatrix().isApprox(q_wb.toRotationMatrix(), 1e-9));
    // The NED heading of the body's forward axis is the mapped W heading.
    const Eigen::Vector3d fwd_w = q_wb * Eigen::Vector3d::UnitX();
    const Eigen::Vector3d fwd_n = q_nf * Eigen::Vector3d::UnitX();
    EXPECT_NEAR(std::remainder(std::atan2(fwd_n.y(), fwd_n.x()) -
                                   ned_yaw_from_world(std::atan2(fwd_w.y(), fwd_w.x())), 2 * M_PI),
                0, 1e-9);
    // A covariance keeps every direction's variance under the map.
    Eigen::Matrix3d a;
    for (int k = 0; k < 9; ++k) a(k / 3, k % 3) = n(rng);
    const Eigen::Matrix3d c = a * a.transpose();
    const Eigen::Vector3d u_w(n(rng), n(rng), n(rng));
    EXPECT_NEAR(u_w.dot(c * u_w), ned_from_world(u_w).dot(ned_covariance_from_world(c) * ned_from_world(u_w)), 1e-9);
    EXPECT_TRUE(world_covariance_from_ned(ned_covariance_from_world(c)).isApprox(c, 1e-12));
  }
}

TEST(Links, TheMemoryPairCarriesBytesBothWays) {
  auto [a, b] = memory_link_pair();
  a->send({1, 2, 3});
  EXPECT_EQ(b->receive(), (std::vector<uint8_t>{1, 2, 3}));
  EXPECT_TRUE(b->receive().empty());
  b->send({4});
  EXPECT_EQ(a->receive(), (std::vector<uint8_t>{4}));
}

TEST(Links, UdpListenerAnswersWhoeverSpokeLast) {
  auto listener = open_link("udp://:24711");
  auto sender = open_link("udp://127.0.0.1:24711");
  EXPECT_FALSE(listener->send({9}));  // nobody to answer yet
  ASSERT_TRUE(sender->send({1, 2}));
  std::vector<uint8_t> got;
  for (int i = 0; i < 1000 && got.empty(); ++i) {
    got = listener->receive();
    if (got.empty()) usleep(1000);
  }
  EXPECT_EQ(got, (std::vector<uint8_t>{1, 2}));
  ASSERT_TRUE(listener->send({3}));
  got.clear();
  for (int i = 0; i < 1000 && got.empty(); ++i) {
    got = sender->receive();
    if (got.empty()) usleep(1000);
  }
  EXPECT_EQ(got, (std::vector<uint8_t>{3}));
}

TEST(Links, ASerialDeviceCarriesFramesThroughAPseudoTerminal) {
  int controller = -1, device = -1;
  char name[256] = {};
  ASSERT_EQ(openpty(&controller, &device, name, nullptr, nullptr), 0);
  auto link = open_link(std::string(name) + ":115200");
  Encoder encoder(1, 1);
  const auto frame = encoder.encode(sample_heartbeat());
  ASSERT_EQ(write(controller, frame.data(), frame.size()), ssize_t(frame.size()));
  MessageParser parser;
  std::vector<MessageParser::Received> got;
  for (int i = 0; i < 1000 && got.empty(); ++i) {
    const auto bytes = link->receive();
    got = parser.feed(bytes.data(), bytes.size());
    if (got.empty()) usleep(1000);
  }
  ASSERT_EQ(got.size(), 1u);
  EXPECT_TRUE(std::holds_alternative<Heartbeat>(got[0].message));
  close(controller);
  close(device);
}

TEST(Links, MalformedUrlsAreRefusedWithTheReason) {
  EXPECT_THROW(open_link("tcp://x:1"), std::invalid_argument);
  EXPECT_THROW(open_link("udp://host"), std::invalid_argument);
  EXPECT_THROW(open_link("udp://:99999"), std::invalid_argument);
  EXPECT_THROW(open_link("/dev/ttyX:12x"), std::invalid_argument);
  EXPECT_THROW(open_link("serial:/dev/does-not-exist:115200"), std::runtime_error);
}

}  // namespace
}  // namespace mpcde::mavlink
