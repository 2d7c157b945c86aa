// mpcde-px4-bridge's module against the simulator's MAVLink test vehicle over real UDP sockets on
// loopback, the vehicle flown by the simulator's quadrotor model and controller: each path of the
// flight's state machine and each failsafe, from the ground and back to it.
#include <gtest/gtest.h>
#include <poll.h>
#include <unistd.h>

#include <functional>

#include "mpcde/mavlink/link.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/offboard_state_t.hpp"
#include "mpcde/px4_bridge/px4_bridge_module.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/sim/attitude.hpp"
#include "mpcde/sim/controller.hpp"
#include "mpcde/sim/mavlink_test_vehicle.hpp"
#include "mpcde/sim/quadrotor.hpp"

namespace mpcde::sim {
namespace {

namespace mv = mavlink;
using px4_bridge::Px4BridgeModule;
constexpr int64_t kStepUs = 10000;  // the vehicle's estimate at 100 Hz

// A link that counts the bytes it moves, so that the loop waits for every datagram sent.
class CountingLink : public mv::Link {
 public:
  explicit CountingLink(std::unique_ptr<mv::Link> inner) : inner_(std::move(inner)) {}
  bool send(const std::vector<uint8_t>& bytes) override {
    if (cut) return true;  // lost on the way
    sent += int64_t(bytes.size());
    return inner_->send(bytes);
  }
  std::vector<uint8_t> receive() override {
    auto bytes = inner_->receive();
    received += int64_t(bytes.size());
    return bytes;
  }
  int fd() const override { return inner_->fd(); }
  std::string describe() const override { return inner_->describe(); }
  // Waits until BYTES have arrived at this end (loopback UDP does not lose them).
  void await(int64_t bytes) {
    for (int i = 0; i < 200 && received + int64_t(backlog.size()) < bytes; ++i) {
      pollfd p{fd(), POLLIN, 0};
      ::poll(&p, 1, 10);
      auto more = receive();
      backlog.insert(backlog.end(), more.begin(), more.end());
    }
  }
  std::vector<uint8_t> take_backlog() {
    std::vector<uint8_t> out;
    out.swap(backlog);
    return out;
  }
  bool cut = false;
  int64_t sent = 0, received = 0;
  std::vector<uint8_t> backlog;

 private:
  std::unique_ptr<mv::Link> inner_;
};

// The bridge's link hands the module what await() gathered first.
class BridgeEnd : public mv::Link {
 public:
  explicit BridgeEnd(CountingLink& link) : link_(link) {}
  bool send(const std::vector<uint8_t>& bytes) override { return link_.send(bytes); }
  std::vector<uint8_t> receive() override {
    auto bytes = link_.take_backlog();
    auto more = link_.receive();
    bytes.insert(bytes.end(), more.begin(), more.end());
    return bytes;
  }
  int fd() const override { return link_.fd(); }
  std::string describe() const override { return link_.describe(); }

 private:
  CountingLink& link_;
};

struct Loop {
  explicit Loop(px4_bridge::Params params = {}, TestVehicleParams vehicle_params = {})
      : port(20000 + getpid() % 30000),
        vehicle_link(mv::open_link("udp://:" + std::to_string(port))),
        bridge_link(mv::open_link("udp://127.0.0.1:" + std::to_string(port))),
        bridge_end(bridge_link),
        quad_params(),
        quad(quad_params, Quadrotor::hovering_at(ground, 0.0, quad_params)),
        controller(ControllerGains{}, quad_params),
        vehicle(vehicle_params, ground, 0.0) {
    bridge.emplace(ModuleContext{bus, 1}, params, bridge_end);
    bus.lcm().subscribeFunction(channels::kOffboardState, &Loop::on_state, this);
    bus.lcm().subscribeFunction(channels::kOdometry, &Loop::on_odometry, this);
  }

  static void on_state(const lcm::ReceiveBuffer* b, const std::string&, Loop* self) {
    auto m = decode_message<offboard_state_t>(b->data, int(b->data_size));
    if (m && (self->states.empty() || self->states.back() != m->state)) {
      self->states.push_back(m->state);
      self->reasons.push_back(m->reason);
    }
  }
  static void on_odometry(const lcm::ReceiveBuffer* b, const std::string&, Loop* self) {
    if (auto m = decode_message<odometry_t>(b->data, int(b->data_size))) self->odometry = *m;
  }

  // A planner's SETPOINT toward GOAL from the bridge's ODOMETRY at 0.5 m/s.
  void fly_towards(int64_t t) {
    if (!planner_on || !odometry) return;
    const Eigen::Vector3d p(odometry->pose.position[0], odometry->pose.position[1],
                            odometry->pose.position[2]);
    const Eigen::Vector3d to_goal = goal - p;
    const double d = to_goal.norm();
    setpoint::Setpoint sp;
    sp.mode = planner_mode;
    if (d > 1e-6) {
      sp.position = p + to_goal / d * std::min(d, 0.25);
      sp.velocity = to_goal / d * std::min(0.5, d);
    } else {
      sp.position = goal;
    }
    const auto msg = setpoint::to_message(sp, t);
    bus.lcm().publish(channels::kSetpoint, &msg);
    bus.drain();
  }

  void send_mission() {
    mission_v3_t m{};
    m.utime = now;
    for (int k = 0; k < 3; ++k) m.goal[k] = goal[k];
    m.goal_tolerance_m = 0.3;
    m.max_velocity_mps = 1;
    m.max_acceleration_mps2 = 2;
    m.max_yaw_rate_rad_s = 2;
    m.swarm_clearance_m = 0.7;
    bus.lcm().publish(channels::kMission, &m);
    bus.drain();
  }

  void step() {
    now += kStepUs;
    // The vehicle speaks.
    std::vector<mv::Message> out = vehicle.telemetry(now);
    if (estimate_on) {
      const QuadrotorState& s = quad.state();
      TestVehicleEstimate e{now, s.position, s.velocity, s.attitude, s.angular_velocity_body};
      out.push_back(vehicle.odometry(e));
    }
    for (auto& r : replies) out.push_back(r);
    replies.clear();
    std::vector<uint8_t> bytes;
    for (const auto& m : out) {
      auto f = vehicle_encoder.encode(m);
      bytes.insert(bytes.end(), f.begin(), f.end());
    }
    bytes.insert(bytes.end(), garbage.begin(), garbage.end());
    garbage.clear();
    // (Until the bridge has spoken, the listening vehicle has nobody to send to.)
    if (!link_cut && vehicle_link->send(bytes)) {
      vehicle_sent += int64_t(bytes.size());
      bridge_link.await(vehicle_sent);
    }
    // The bridge hears it and answers; the planner and the operator have their say.
    bridge->poll_link();
    bus.drain();
    fly_towards(now);
    bridge_link.cut = link_cut;
    // The vehicle hears the bridge.
    const int64_t expected = bridge_link.sent;
    std::vector<uint8_t> heard;
    for (int i = 0; i < 200 && vehicle_received + int64_t(heard.size()) < expected; ++i) {
      pollfd p{vehicle_link->fd(), POLLIN, 0};
      ::poll(&p, 1, 10);
      auto more = vehicle_link->receive();
      heard.insert(heard.end(), more.begin(), more.end());
    }
    vehicle_received += int64_t(heard.size());
    for (const auto& r : vehicle_parser.feed(heard.data(), heard.size())) {
      if (deaf_to_setpoints && std::holds_alternative<mv::SetPositionTargetLocalNed>(r.message)) continue;
      if (const auto* c = std::get_if<mv::CommandLong>(&r.message);
          c && deaf_to_land && c->command == mv::mav_cmd::kNavLand) {
        continue;
      }
      vehicle.receive(now, r.message, replies);
    }
    // The physics, 2 ms at a time.
    for (int k = 0; k < 5; ++k) {
      const int64_t t = now + k * 2000;
      const QuadrotorState& s = quad.state();
      const setpoint::Setpoint sp = vehicle.command(t, s.position, yaw_of(s.attitude), s.velocity.z());
      if (!vehicle.resting()) quad.step(0.002, controller.compute(s, sp));
      quad.stand_on(vehicle.ground_z());
    }
    if (current() == "landing" || current() == "landed") lowest = std::min(lowest, height());
  }

  void run_for(double seconds) {
    for (int64_t end = now + int64_t(seconds * 1e6); now < end;) step();
  }
  // Steps until the bridge is in STATE, at most SECONDS; whether it got there.
  bool run_until(const std::string& state, double seconds) {
    for (int64_t end = now + int64_t(seconds * 1e6); now < end;) {
      step();
      if (current() == state) return true;
    }
    return false;
  }
  std::string current() const { return px4_bridge::state_name(bridge->controller().state()); }
  std::string reason() const { return bridge->controller().reason(); }
  double height() const { return quad.state().position.z(); }

  // Takes off and flies until the bridge flies the planner's setpoints.
  void take_off() {
    send_mission();
    ASSERT_TRUE(run_until("fly", 15)) << "stuck in " << current() << ": " << reason();
  }

  Eigen::Vector3d ground{0, 0, 0.2};
  Eigen::Vector3d goal{4, 1, 1.2};
  int port;
  Bus bus{"memq://"};
  std::unique_ptr<mv::Link> vehicle_link;
  CountingLink bridge_link;
  BridgeEnd bridge_end;
  std::optional<Px4BridgeModule> bridge;
  QuadrotorParams quad_params;
  Quadrotor quad;
  TrackingController controller;
  MavlinkTestVehicle vehicle;
  mv::MessageParser vehicle_parser;
  mv::Encoder vehicle_encoder{1, 1};
  std::vector<mv::Message> replies;
  std::vector<uint8_t> garbage;
  int64_t vehicle_sent = 0, vehicle_received = 0;
  int64_t now = 0;
  bool planner_on = true, estimate_on = true, link_cut = false, deaf_to_setpoints = false,
       deaf_to_land = false;
  setpoint::Mode planner_mode = setpoint::Mode::kTrack;
  std::optional<odometry_t> odometry;
  std::vector<std::string> states, reasons;
  double lowest = 1e9;  // m: the least height while landing and after
};

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s;
}

TEST(Px4BridgeLoop, FliesFromTheGroundToTheGoalAndLands) {
  Loop loop;
  loop.run_for(2);
  EXPECT_EQ(loop.current(), "standby");  // no mission: no go
  EXPECT_FALSE(loop.vehicle.armed());
  ASSERT_TRUE(loop.odometry);  // the vehicle's estimate on the bus, in W
  EXPECT_NEAR(loop.odometry->pose.position[2], 0.2, 1e-3);
  loop.take_off();
  EXPECT_GT(loop.height(), 1.05);  // climbed to the goal's height
  ASSERT_TRUE(loop.run_until("landed", 40)) << loop.current() << ": " << loop.reason();
  EXPECT_EQ(joined(loop.states), "wait_vehicle standby request_offboard arming takeoff fly landing landed");
  EXPECT_EQ(loop.reasons[6], "at the goal");
  EXPECT_FALSE(loop.vehicle.armed());
  EXPECT_LT((loop.quad.state().position.head<2>() - loop.goal.head<2>()).norm(), 0.35);
  EXPECT_NEAR(loop.height(), 0.2, 0.03);
  EXPECT_GT(loop.lowest, 0.17);  // set down, not through the ground
  EXPECT_EQ(loop.bridge->status().messages_rejected, 0);
  // The stream ran at 50 Hz from standby on.
  EXPECT_GT(loop.bridge->setpoints_sent(), 40 * loop.now / 1000000);
}

TEST(Px4BridgeLoop, OffboardRefusedWithoutTheSetpointStream) {
  Loop loop;
  loop.deaf_to_setpoints = true;  // the setpoints never reach the vehicle
  loop.send_mission();
  ASSERT_TRUE(loop.run_until("refused", 10)) << loop.current();
  EXPECT_EQ(loop.reason(), "offboard refused: denied");
  loop.run_for(2);
  EXPECT_FALSE(loop.vehicle.armed());
  EXPECT_EQ(loop.current(), "refused");
}

TEST(Px4BridgeLoop, NoTakeoffOnALowBattery) {
  Loop loop;
  loop.vehicle.set_battery_percent(12);
  loop.send_mission();
  ASSERT_TRUE(loop.run_until("refused", 10)) << loop.current();
  EXPECT_EQ(loop.reason(), "battery low: 12 %: no takeoff");
  EXPECT_FALSE(loop.vehicle.armed());
}

TEST(Px4BridgeLoop, ArmingRefusedByTheVehicle) {
  px4_bridge::Params params;
  params.offboard.battery_low_percent = 5;  // the bridge would go; the vehicle's check says no
  Loop loop(params);
  loop.vehicle.set_battery_percent(10);
  loop.send_mission();
  ASSERT_TRUE(loop.run_until("refused", 10)) << loop.current();
  EXPECT_EQ(loop.reason(), "arming refused: denied");
  EXPECT_FALSE(loop.vehicle.armed());
}

TEST(Px4BridgeLoop, LandsWhenTheBatteryRunsLowInFlight) {
  Loop loop;
  loop.take_off();
  loop.vehicle.set_battery_percent(18);
  ASSERT_TRUE(loop.run_until("landing", 3));
  EXPECT_EQ(loop.reason(), "battery low: 18 %");
  ASSERT_TRUE(loop.run_until("landed", 15)) << loop.current();
  EXPECT_NEAR(loop.height(), 0.2, 0.05);
}

TEST(Px4BridgeLoop, HoldsOnStaleSetpointsResumesWhenTheyComeBack) {
  Loop loop;
  loop.take_off();
  loop.run_for(1);
  loop.planner_on = false;
  // The planner silent: nothing else moves the bridge's clock but the vehicle's stamps.
  ASSERT_TRUE(loop.run_until("hold", 2));
  EXPECT_NE(loop.reason().find("stale"), std::string::npos);
  const Eigen::Vector3d held = loop.quad.state().position;
  loop.run_for(1.5);
  EXPECT_LT((loop.quad.state().position - held).norm(), 0.3);  // braked and held
  loop.planner_on = true;
  ASSERT_TRUE(loop.run_until("fly", 1));
  EXPECT_EQ(loop.reason(), "the planner's setpoints are back");
}

TEST(Px4BridgeLoop, LandsWhenTheSetpointsStayStale) {
  Loop loop;
  loop.take_off();
  loop.planner_on = false;
  ASSERT_TRUE(loop.run_until("hold", 2));
  ASSERT_TRUE(loop.run_until("landing", 4));
  EXPECT_NE(loop.reason().find("stale for 3.0"), std::string::npos) << loop.reason();
  ASSERT_TRUE(loop.run_until("landed", 15)) << loop.current();
}

TEST(Px4BridgeLoop, StandsByWhenTheVehicleDropsOffboard) {
  Loop loop;
  loop.take_off();
  loop.deaf_to_setpoints = true;  // the stream stops reaching the vehicle: after 0.5 s it holds
  ASSERT_TRUE(loop.run_until("pilot_control", 3)) << loop.current();
  EXPECT_NE(loop.reason().find("offboard dropped by the vehicle"), std::string::npos) << loop.reason();
  EXPECT_EQ(loop.vehicle.mode(), MavlinkTestVehicle::Mode::kHold);
  loop.deaf_to_setpoints = false;
  loop.run_for(2);
  EXPECT_EQ(loop.current(), "pilot_control");  // it does not take the vehicle back
  EXPECT_EQ(loop.vehicle.mode(), MavlinkTestVehicle::Mode::kHold);
}

TEST(Px4BridgeLoop, ALostLinkWhileThePilotFliesLeavesItThePilots) {
  Loop loop;
  loop.take_off();
  loop.deaf_to_setpoints = true;
  ASSERT_TRUE(loop.run_until("pilot_control", 3)) << loop.current();
  loop.link_cut = true;
  loop.run_for(3);
  EXPECT_EQ(loop.current(), "pilot_control");
  EXPECT_NE(loop.reason().find("link lost"), std::string::npos) << loop.reason();
  loop.link_cut = false;
  loop.run_for(3);
  EXPECT_EQ(loop.current(), "pilot_control");  // no land command: the pilot has it
  EXPECT_EQ(loop.vehicle.mode(), MavlinkTestVehicle::Mode::kHold);
  EXPECT_TRUE(loop.vehicle.armed());
}

TEST(Px4BridgeLoop, ALandTheVehicleNeverAnswersIsFlownDownAndDisarmed) {
  Loop loop;
  loop.take_off();
  loop.deaf_to_land = true;  // NAV_LAND never reaches the vehicle
  loop.planner_mode = setpoint::Mode::kLand;
  ASSERT_TRUE(loop.run_until("landing", 1));
  ASSERT_TRUE(loop.run_until("landed", 20)) << loop.current() << ": " << loop.reason();
  EXPECT_NE(loop.reason().find("land refused (no answer): descending on offboard setpoints"),
            std::string::npos)
      << loop.reason();
  EXPECT_FALSE(loop.vehicle.armed());
  EXPECT_NEAR(loop.height(), 0.2, 0.03);
  EXPECT_GT(loop.lowest, 0.17);
}

TEST(Px4BridgeLoop, NoticesALostLinkAndLandsWhenItReturns) {
  Loop loop;
  loop.take_off();
  loop.link_cut = true;
  ASSERT_TRUE(loop.run_until("link_lost", 3)) << loop.current();
  EXPECT_NE(loop.reason().find("link lost"), std::string::npos);
  EXPECT_EQ(loop.vehicle.mode(), MavlinkTestVehicle::Mode::kHold);  // its own failsafe
  loop.link_cut = false;
  ASSERT_TRUE(loop.run_until("landing", 3)) << loop.current();
  EXPECT_EQ(loop.reason(), "the link came back after it was lost: landing");
  ASSERT_TRUE(loop.run_until("landed", 15)) << loop.current();
}

TEST(Px4BridgeLoop, TheLinkWatchdogNoticesASilentVehicleWithNoStampComing) {
  Loop loop;
  loop.take_off();
  loop.link_cut = true;
  loop.planner_on = false;  // nothing stamps the bridge's clock at all now
  loop.run_for(2);
  EXPECT_EQ(loop.current(), "fly");         // its clock stands still: nothing can be noticed
  loop.bridge->clock_stalled_for(2000000);  // what process mode's wall-clock watchdog calls
  EXPECT_EQ(loop.current(), "link_lost");
}

TEST(Px4BridgeLoop, LandsWhenTheEstimateIsLost) {
  Loop loop;
  loop.take_off();
  loop.estimate_on = false;
  ASSERT_TRUE(loop.run_until("landing", 2)) << loop.current();
  EXPECT_NE(loop.reason().find("estimate lost"), std::string::npos);
  ASSERT_TRUE(loop.run_until("landed", 15)) << loop.current();
}

TEST(Px4BridgeLoop, LandsOnTheOperatorsCommand) {
  Loop loop;
  loop.take_off();
  flight_command_t cmd{};
  cmd.utime = loop.now;
  cmd.command = flight_command_t::COMMAND_LAND;
  loop.bus.lcm().publish(channels::kFlightCommand, &cmd);
  loop.bus.drain();
  ASSERT_TRUE(loop.run_until("landing", 1));
  EXPECT_EQ(loop.reason(), "the operator's land command");
  ASSERT_TRUE(loop.run_until("landed", 15)) << loop.current();
}

TEST(Px4BridgeLoop, LandsWhenTheFlightBridgesFailsafeLands) {
  Loop loop;
  loop.take_off();
  loop.planner_mode = setpoint::Mode::kLand;
  ASSERT_TRUE(loop.run_until("landing", 1));
  EXPECT_EQ(loop.reason(), "the flight bridge lands (its failsafe)");
}

TEST(Px4BridgeLoop, BadBytesOnTheLinkAreCountedAndTheFlightGoesOn) {
  Loop loop;
  loop.take_off();
  mv::Encoder other(1, 1);
  auto bad = other.encode(mv::Heartbeat{});
  bad[bad.size() - 1] ^= 0xFF;  // a bad checksum
  loop.garbage = bad;
  loop.garbage.insert(loop.garbage.end(), {0xFE, 3, 0, 1, 1, 0, 1, 2, 3, 0, 0});  // MAVLink 1
  loop.run_for(1);
  EXPECT_EQ(loop.bridge->status().messages_rejected, 2);
  EXPECT_EQ(loop.current(), "fly");
}

}  // namespace
}  // namespace mpcde::sim
