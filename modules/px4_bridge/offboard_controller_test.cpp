#include "mpcde/px4_bridge/offboard_controller.hpp"

#include "mpcde/mavlink/frames.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mpcde::px4_bridge {
namespace {

namespace mv = mavlink;
constexpr int64_t kMs = 1000;

TEST(Estimate, OdometryInNedWithBodyVelocityBecomesWorldValues) {
  // Yawed 90 degrees east in NED (facing east = facing right in W, yaw -90 degrees), flying
  // forward at 2 m/s, 1.5 m up, 3 m north and 4 m east.
  mv::Odometry odom;
  odom.time_usec = 12345678;
  odom.x = 3, odom.y = 4, odom.z = -1.5f;
  const Eigen::Quaterniond q_nf(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()));
  odom.q = {float(q_nf.w()), float(q_nf.x()), float(q_nf.y()), float(q_nf.z())};
  odom.vx = 2;  // body FRD forward
  odom.yawspeed = 0.3f;  // turning right
  odom.frame_id = mv::mav_frame::kLocalNed;
  odom.child_frame_id = 12;  // MAV_FRAME_BODY_FRD
  odom.pose_covariance.fill(0);
  odom.pose_covariance[0] = 0.01f;   // x x
  odom.pose_covariance[1] = 0.002f;  // x y
  odom.pose_covariance[6] = 0.04f;   // y y
  std::string why;
  const auto e = estimate_from(odom, &why);
  ASSERT_TRUE(e) << why;
  EXPECT_EQ(e->utime, 12345678);
  EXPECT_TRUE(e->position.isApprox(Eigen::Vector3d(3, -4, 1.5), 1e-6));
  EXPECT_TRUE(e->velocity.isApprox(Eigen::Vector3d(0, -2, 0), 1e-6));  // east is -y in W
  const Eigen::Vector3d forward = e->attitude * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(std::atan2(forward.y(), forward.x()), -M_PI / 2, 1e-6);
  EXPECT_NEAR(e->angular_velocity.z(), -0.3, 1e-6);
  EXPECT_NEAR(e->position_covariance(0, 1), -0.002, 1e-9);  // y flips sign
  EXPECT_NEAR(e->position_covariance(1, 1), 0.04, 1e-9);

  odom.frame_id = 8;  // MAV_FRAME_BODY_NED: not a local frame
  EXPECT_FALSE(estimate_from(odom, &why));
  EXPECT_NE(why.find("not local NED"), std::string::npos);
  odom.frame_id = mv::mav_frame::kLocalNed;
  odom.x = std::nanf("");
  EXPECT_FALSE(estimate_from(odom, &why));
}

TEST(Setpoint, IsSentInNedWithEveryFieldUsed) {
  setpoint::Setpoint sp;
  sp.position = {1, 2, 3};
  sp.velocity = {0.5, -0.5, 0.1};
  sp.acceleration = {0, 1, -1};
  sp.yaw = 0.4;
  sp.yaw_rate = 0.2;
  const auto m = setpoint_message(sp, 2500 * kMs, OffboardParams{});
  EXPECT_EQ(m.time_boot_ms, 2500u);
  EXPECT_FLOAT_EQ(m.y, -2);
  EXPECT_FLOAT_EQ(m.z, -3);
  EXPECT_FLOAT_EQ(m.vy, 0.5);
  EXPECT_FLOAT_EQ(m.afz, 1);
  EXPECT_FLOAT_EQ(m.yaw, -0.4f);
  EXPECT_FLOAT_EQ(m.yaw_rate, -0.2f);
  EXPECT_EQ(m.type_mask, 0);
  EXPECT_EQ(m.coordinate_frame, mv::mav_frame::kLocalNed);
}

// The vehicle's side played by hand: what the bridge asks for and when.
struct Script {
  OffboardController c{OffboardParams{}};
  int64_t now = 0;
  std::vector<mv::Message> sent;
  mv::Heartbeat hb;
  VehicleEstimate estimate;

  void step(int64_t dt_us = 10 * kMs) {
    now += dt_us;
    c.on_heartbeat(now, hb);
    estimate.utime = now;
    c.on_estimate(now, estimate);
    for (auto& m : c.tick(now)) sent.push_back(m);
  }
  template <class M> int count() const {
    int n = 0;
    for (const auto& m : sent) n += std::holds_alternative<M>(m);
    return n;
  }
  std::optional<mv::CommandLong> last_command() const {
    for (auto it = sent.rbegin(); it != sent.rend(); ++it) {
      if (auto* c = std::get_if<mv::CommandLong>(&*it)) return *c;
    }
    return std::nullopt;
  }
};

TEST(Controller, StreamsBeforeAskingAndAsksOnlyOnTheGo) {
  Script s;
  s.hb.autopilot = mv::mav_autopilot::kPx4;
  for (int i = 0; i < 300; ++i) s.step();  // 3 s, no mission
  EXPECT_EQ(s.c.state(), State::kStandby);
  EXPECT_EQ(s.count<mv::CommandLong>(), 0);
  EXPECT_GE(s.count<mv::SetPositionTargetLocalNed>(), 140);  // 50 Hz
  s.c.on_mission(s.now, {5, 0, 1.2}, 0.5);
  s.step();
  EXPECT_EQ(s.c.state(), State::kRequestOffboard);
  ASSERT_TRUE(s.last_command());
  EXPECT_EQ(s.last_command()->command, mv::mav_cmd::kDoSetMode);
  EXPECT_EQ(s.last_command()->param2, mv::px4_mode::kMainOffboard);
}

TEST(Controller, ARefusedModeIsRetriedThenFinal) {
  Script s;
  s.hb.autopilot = mv::mav_autopilot::kPx4;
  s.c.on_mission(0, {5, 0, 1.2}, 0.5);
  for (int i = 0; i < 120; ++i) s.step();
  ASSERT_EQ(s.c.state(), State::kRequestOffboard);
  mv::CommandAck nack;
  nack.command = mv::mav_cmd::kDoSetMode;
  nack.result = mv::mav_result::kTemporarilyRejected;
  for (int i = 0; i < 400 && s.c.state() == State::kRequestOffboard; ++i) {
    if (i % 50 == 0) s.c.on_command_ack(s.now, nack);
    s.step();
  }
  EXPECT_EQ(s.c.state(), State::kRefused);
  EXPECT_EQ(s.c.reason(), "offboard refused: temporarily rejected");
  EXPECT_EQ(s.count<mv::CommandLong>(), 3);  // command_attempts
}

TEST(Controller, TheOperatorsLandBeforeTakeoffWithdrawsTheGo) {
  Script s;
  s.hb.autopilot = mv::mav_autopilot::kPx4;
  s.c.on_mission(0, {5, 0, 1.2}, 0.5);
  for (int i = 0; i < 120 && s.c.state() != State::kRequestOffboard; ++i) s.step();
  ASSERT_EQ(s.c.state(), State::kRequestOffboard);
  mv::CommandAck ack;
  ack.command = mv::mav_cmd::kDoSetMode;
  ack.result = mv::mav_result::kAccepted;
  s.c.on_command_ack(s.now, ack);
  s.hb.custom_mode = mv::px4_mode::custom_mode(mv::px4_mode::kMainOffboard);
  s.step();
  ASSERT_EQ(s.c.state(), State::kArming);
  s.c.request_land(s.now, "the operator's land command");
  s.step();
  EXPECT_EQ(s.c.state(), State::kStandby);
  EXPECT_EQ(s.c.reason(), "the operator's land command: no takeoff");
  const int commands = s.count<mv::CommandLong>();
  for (int i = 0; i < 500; ++i) s.step();  // 5 s: no retry of the arming, no new go
  EXPECT_EQ(s.count<mv::CommandLong>(), commands);
  EXPECT_EQ(s.c.state(), State::kStandby);
}

TEST(Controller, AnAcceptedModeTheHeartbeatNeverShowsIsARefusal) {
  Script s;
  s.hb.autopilot = mv::mav_autopilot::kPx4;  // stays in hold whatever it acknowledges
  s.c.on_mission(0, {5, 0, 1.2}, 0.5);
  for (int i = 0; i < 120 && s.c.state() != State::kRequestOffboard; ++i) s.step();
  mv::CommandAck ack;
  ack.command = mv::mav_cmd::kDoSetMode;
  ack.result = mv::mav_result::kAccepted;
  s.c.on_command_ack(s.now, ack);
  s.step();  // taken at its word: arming comes next, then the heartbeat contradicts it
  for (int i = 0; i < 600 && s.c.state() != State::kRefused; ++i) s.step();
  EXPECT_EQ(s.c.state(), State::kRefused);
  EXPECT_NE(s.c.reason().find("does not show"), std::string::npos) << s.c.reason();
}

}  // namespace
}  // namespace mpcde::px4_bridge
