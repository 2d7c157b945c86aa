#include "mpcde/flight_bridge/flight_bridge_module.hpp"

#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/module_status_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"

#include <gtest/gtest.h>

#include <map>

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

TEST(FlightBridgeModule, PublishesSetpointsAtItsRateAndRejectsBadTrajectories) {
  Bus bus("memq://");
  flight_bridge::FlightBridgeModule bridge({bus, 1}, flight_bridge::Params{});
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

TEST(FlightBridgeModule, APlannerThatFallsSilentMidFlightMeansBrakeHoverThenLand) {
  // A 30 s trajectory, flown; the optimiser's last sign of life is at 1 s. With its status coming
  // every second the plan is flown to the end; without, the bridge brakes at planner_timeout_s
  // after that, and lands land_after_s later, saying so in its status.
  for (const bool planner_alive : {true, false}) {
    Bus bus("memq://");
    flight_bridge::FlightBridgeModule bridge({bus, 1}, flight_bridge::Params{});
    SetpointLog log;
    bus.lcm().subscribe(channels::kSetpoint, &SetpointLog::on, &log);
    trajectory::PolynomialTrajectory::Coefficients c =
        trajectory::PolynomialTrajectory::Coefficients::Zero();
    c(2, 0) = 1.2;
    const auto plan = trajectory::PolynomialTrajectory(1000000, {30.0}, {c}).to_message(1000000, 1);
    bus.lcm().publish(channels::kTrajectory, &plan);
    const flight_bridge::Params p;
    const std::string status_channel = channels::status_channel("traj_optimizer");
    std::map<int8_t, int64_t> first_of_mode;
    for (int64_t t = 1000000; t <= 12000000; t += 10000) {
      const odometry_t o = odometry_at(t);
      bus.lcm().publish(channels::kOdometry, &o);
      if (planner_alive && t % 1000000 == 0) {
        module_status_t status{};
        status.utime = t;
        status.module = "traj_optimizer";
        bus.lcm().publish(status_channel, &status);
      }
      bus.drain();
      first_of_mode.emplace(log.seen.back().mode, t);
    }
    if (planner_alive) {
      EXPECT_EQ(first_of_mode.size(), 1u);
      EXPECT_EQ(log.seen.back().mode, flight_setpoint_t::MODE_TRACK);
      continue;
    }
    const int64_t silent = 1000000 + seconds_to_utime(p.generator.planner_timeout_s);
    ASSERT_TRUE(first_of_mode.count(flight_setpoint_t::MODE_HOVER));
    EXPECT_NEAR(double(first_of_mode[flight_setpoint_t::MODE_HOVER]), double(silent), 20000.0);
    ASSERT_TRUE(first_of_mode.count(flight_setpoint_t::MODE_LAND));
    EXPECT_NEAR(double(first_of_mode[flight_setpoint_t::MODE_LAND]),
                double(silent + seconds_to_utime(p.generator.land_after_s)), 20000.0);
    EXPECT_EQ(log.seen.back().mode, flight_setpoint_t::MODE_LAND);
    EXPECT_NEAR(log.seen.back().position[2], p.generator.land_height_m, 1e-9);
    EXPECT_NE(bridge.status().last_error.find("planner silent; landed"), std::string::npos)
        << bridge.status().last_error;
  }
}
