// The shell on an in-process bus: rate, robustness to bad input, the window following odometry
// (the round trip of a forest flight's map is in sim/eval/depth_mapper/).
#include "mpcde/depth_mapper/depth_mapper_module.hpp"
#include "mpcde/depth_mapper/test_support.hpp"

#include "mpcde/local_map_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace mpcde;
using namespace mpcde::depth_mapper;
using namespace mpcde::depth_mapper::test_support;

namespace {

// A 32 x 24 camera at (0, 0, 1.5) looking along +x at a wall 2 m away.
depth_image_t wall_image(int64_t utime) {
  depth_image_t msg{};
  msg.utime = utime;
  msg.intrinsics = {32, 24, 16.0, 16.0, 16.0, 12.0};
  Eigen::Matrix3d optical_to_world;
  optical_to_world << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  msg.camera_pose = make_pose({0, 0, 1.5}, Eigen::Quaterniond(optical_to_world));
  msg.min_range_m = 0.3f;
  msg.max_range_m = 5.0f;
  set_array(msg.depth_m, msg.num_pixels, std::vector<float>(32 * 24, 2.0f));
  return msg;
}

class ShellTest : public ::testing::Test {
 protected:
  ShellTest() : mapper_({bus_, 1}, DepthMapperModule::Params{}) {
    bus_.lcm().subscribe(channels::kLocalMap, &MapCollector::on_map, &published_);
  }
  template <class Msg>
  void send(const std::string& channel, const Msg& msg) {
    bus_.lcm().publish(channel, &msg);
    bus_.drain();
  }
  void send_depth(const depth_image_t& msg) { send(channels::kDepth, msg); }

  Bus bus_{"memq://"};
  DepthMapperModule mapper_;
  MapCollector published_;
};

}  // namespace

TEST_F(ShellTest, PublishesTenMapsASecondFromFifteenImagesASecond) {
  const int64_t frame_us = seconds_to_utime(1.0 / 15);
  for (int n = 0; n < 45; ++n) send_depth(wall_image(n * frame_us));
  ASSERT_GE(published_.maps.size(), 30u);  // 3 s of module time
  EXPECT_LE(published_.maps.size(), 31u);
  for (std::size_t m = 1; m < published_.maps.size(); ++m) {
    EXPECT_LE(published_.maps[m].utime - published_.maps[m - 1].utime, 2 * frame_us + 1);
  }
  EXPECT_EQ(mapper_.status().messages_rejected, 0);
  EXPECT_LT(published_.maps.back().getEncodedSize(), 64 * 1024);
}

TEST_F(ShellTest, BadImagesAreRejectedAndLeaveTheMapAsItWas) {
  for (int n = 0; n < 3; ++n) send_depth(wall_image(n * 66667));
  const std::vector<local_map::CellState> before = mapper_.local_map().cells();
  int64_t utime = 2 * 66667;  // on from the good images' clock
  auto spoiled = [&](auto&& spoil) {
    depth_image_t msg = wall_image(utime += 66667);
    spoil(msg);
    return msg;
  };
  const std::vector<depth_image_t> bad = {
      spoiled([](depth_image_t& m) { m.utime = 66667; }),   // older than the last one
      spoiled([](depth_image_t& m) { m.intrinsics.width = 31; }),     // 31 x 24 != num_pixels
      spoiled([](depth_image_t& m) { m.intrinsics.height = 0; }),
      spoiled([](depth_image_t& m) {
        m.intrinsics.width = 5000;
        m.intrinsics.height = 1;
        set_array(m.depth_m, m.num_pixels, std::vector<float>(5000, 2.0f));
      }),
      spoiled([](depth_image_t& m) { m.intrinsics.fx = 0; }),
      spoiled([](depth_image_t& m) { m.intrinsics.cy = NAN; }),
      spoiled([](depth_image_t& m) { m.min_range_m = 6.0f; }),
      spoiled([](depth_image_t& m) { m.max_range_m = INFINITY; }),
      spoiled([](depth_image_t& m) { m.camera_pose.position[1] = NAN; }),
      spoiled([](depth_image_t& m) { m.camera_pose.position[0] = 1e300; }),  // inf in float
      spoiled([](depth_image_t& m) { m.camera_pose.orientation[2] = NAN; }),
      spoiled([](depth_image_t& m) {
        for (double& q : m.camera_pose.orientation) q *= 2;  // far from unit: garbage
      }),
  };
  for (const auto& msg : bad) send_depth(msg);
  EXPECT_EQ(mapper_.status().messages_rejected, int64_t(bad.size()));
  EXPECT_EQ(mapper_.status().warnings, 0);
  EXPECT_EQ(mapper_.local_map().cells(), before);

  const char garbage[] = "not a depth image";
  bus_.lcm().publish(channels::kDepth, garbage, sizeof garbage);
  bus_.drain();
  EXPECT_EQ(mapper_.status().messages_rejected, int64_t(bad.size()) + 1);
  EXPECT_EQ(mapper_.local_map().cells(), before);

  // The last good image's time again is a duplicate; an image after the bad ones is fine.
  send_depth(wall_image(2 * 66667));
  EXPECT_EQ(mapper_.status().messages_rejected, int64_t(bad.size()) + 2);
  send_depth(wall_image(utime + 66667));
  EXPECT_EQ(mapper_.status().messages_rejected, int64_t(bad.size()) + 2);

  // Finite, accepted, and yet its rays overflow float: those points are no returns, and what the
  // map holds stays valid (fuzzing found points of no number turned into cell indices).
  depth_image_t extreme = wall_image(utime + 2 * 66667);
  extreme.intrinsics.fx = 1e-40;
  send_depth(extreme);
  EXPECT_EQ(mapper_.status().messages_rejected, int64_t(bad.size()) + 2);
  EXPECT_NO_THROW(mapper_.local_map().cells());
}

TEST_F(ShellTest, NearlyUnitQuaternionsAreRenormalisedWithAWarning) {
  Bus other_bus("memq://");
  DepthMapperModule reference({other_bus, 1}, DepthMapperModule::Params{});
  for (int n = 0; n < 3; ++n) {
    depth_image_t msg = wall_image(n * 66667);
    other_bus.lcm().publish(channels::kDepth, &msg);
    for (double& q : msg.camera_pose.orientation) q *= 1.02;
    send_depth(msg);
  }
  other_bus.drain();
  EXPECT_EQ(mapper_.status().messages_rejected, 0);
  EXPECT_EQ(mapper_.status().warnings, 3);
  EXPECT_NE(mapper_.status().last_error.find("renormalised"), std::string::npos);
  EXPECT_EQ(mapper_.local_map().cells(), reference.local_map().cells());
}

TEST_F(ShellTest, NoReturnsAreNotErrors) {
  depth_image_t msg = wall_image(0);
  for (std::size_t p = 0; p < msg.depth_m.size(); ++p) msg.depth_m[p] = p % 2 ? NAN : 0.0f;
  send_depth(msg);
  msg = wall_image(66667);
  msg.depth_m[5] = -1.0f;
  msg.depth_m[6] = INFINITY;
  send_depth(msg);
  EXPECT_EQ(mapper_.status().messages_rejected, 0);
  ASSERT_EQ(published_.maps.size(), 1u);
  const std::vector<local_map::CellState> cells = mapper_.local_map().cells();
  EXPECT_GT(std::count(cells.begin(), cells.end(), local_map::CellState::kOccupied), 0);
}

TEST_F(ShellTest, TheWindowFollowsOdometry) {
  send(channels::kOdometry, odometry_at(10, {3.0, 2.0, 1.0}));
  send_depth(wall_image(20));
  ASSERT_EQ(published_.maps.size(), 1u);
  const local_map_t& map = published_.maps.back();
  EXPECT_NEAR(map.origin[0], 3.0 - 5.0 - 0.05, 1e-9);  // 100 cells, centred on the vehicle's
  EXPECT_NEAR(map.origin[1], 2.0 - 5.0 - 0.05, 1e-9);
  EXPECT_NEAR(map.origin[2], -0.05, 1e-9);             // layers centred on 0 ... 3 m
  EXPECT_EQ(map.size[0], 100);
  EXPECT_EQ(map.size[2], 31);

  send(channels::kOdometry, odometry_at(5, {0.0, 0.0, 1.0}));  // backwards in time
  odometry_t nan_pose = odometry_at(30, {0.0, 0.0, 1.0});
  nan_pose.pose.position[0] = NAN;
  send(channels::kOdometry, nan_pose);
  EXPECT_EQ(mapper_.status().messages_rejected, 2);
  send_depth(wall_image(200000));
  EXPECT_NEAR(published_.maps.back().origin[0], 3.0 - 5.0 - 0.05, 1e-9);
}
