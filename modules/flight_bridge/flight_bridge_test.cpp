#include "flight_bridge.hpp"

#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"

#include <gtest/gtest.h>

using namespace mpcde;

namespace {

struct SetpointLog {
  std::vector<flight_setpoint_t> seen;
  void on(const lcm::ReceiveBuffer*, const std::string&, const flight_setpoint_t* msg) {
    seen.push_back(*msg);
  }
};

odometry_t odometry_at(int64_t utime) {
  odometry_t o{};
  o.utime = utime;
  o.pose = make_pose({0, 0, 1.2}, Eigen::Quaterniond::Identity());
  return o;
}

}  // namespace

TEST(FlightBridge, PublishesSetpointsAtItsRateAndRejectsBadTrajectories) {
  Bus bus("memq://");
  flight_bridge::FlightBridge bridge({bus, 1}, flight_bridge::Params{});
  SetpointLog log;
  bus.lcm().subscribe(channels::kSetpoint, &SetpointLog::on, &log);
  for (int i = 0; i < 100; ++i) {  // 1 s of odometry at 100 Hz
    const odometry_t o = odometry_at(i * 10000);
    bus.lcm().publish(channels::kOdometry, &o);
    bus.drain();
  }
  EXPECT_EQ(log.seen.size(), 50u);
  EXPECT_EQ(log.seen.back().mode, flight_setpoint_t::MODE_HOVER);

  trajectory::PolynomialTrajectory::Coefficients c = trajectory::PolynomialTrajectory::Coefficients::Zero();
  c(2, 0) = std::nan("");
  const auto bad = trajectory::PolynomialTrajectory(1000000, {1.0}, {c}).to_message(1000000, 1);
  bus.lcm().publish(channels::kTrajectory, &bad);
  bus.drain();
  EXPECT_EQ(bridge.status().messages_rejected, 1);
  EXPECT_NE(bridge.status().last_error.find("non-finite"), std::string::npos);

  c(2, 0) = 1.5;
  const auto good = trajectory::PolynomialTrajectory(1000000, {1.0}, {c}).to_message(1000000, 2);
  bus.lcm().publish(channels::kTrajectory, &good);
  const odometry_t o = odometry_at(1020000);
  bus.lcm().publish(channels::kOdometry, &o);
  bus.drain();
  EXPECT_EQ(log.seen.back().mode, flight_setpoint_t::MODE_TRACK);
  EXPECT_DOUBLE_EQ(log.seen.back().position[2], 1.5);
}
