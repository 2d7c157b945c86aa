#include "mpcde/yaw_planner/yaw_planner_module.hpp"

#include "mpcde/yaw_planner/test_support.hpp"

#include "mpcde/mission_v3_t.hpp"
#include "mpcde/replan_request_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/yaw_plan_t.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mpcde;
using namespace mpcde::yaw_planner;
using namespace mpcde::yaw_planner::test_support;

namespace {

constexpr int64_t kStartUtime = 5000000;
const Eigen::Vector3d kStart(0.05, 0.05, 1.05);

struct Outputs {
  std::vector<yaw_plan_t> plans;
  std::vector<replan_request_t> requests;
  void on_plan(const lcm::ReceiveBuffer*, const std::string&, const yaw_plan_t* m) {
    plans.push_back(*m);
  }
  void on_request(const lcm::ReceiveBuffer*, const std::string&, const replan_request_t* m) {
    requests.push_back(*m);
  }
};

// The paper's modes alone (the watch off): the watch's looks are tested on their own.
Params paper_modes() {
  Params p;
  p.enable_watching = false;
  return p;
}

class Shell : public ::testing::Test {
 protected:
  explicit Shell(Params params = paper_modes()) : module({bus, 1}, params) {
    bus.lcm().subscribe(channels::kYawPlan, &Outputs::on_plan, &out);
    bus.lcm().subscribe(channels::kReplanRequest, &Outputs::on_request, &out);
  }
  // Odometry at 100 Hz for SECONDS from the module's clock on, yaw YAW.
  void fly(double seconds, double yaw) {
    for (int k = 0; k < int(std::lround(seconds * 100)); ++k) {
      odometry_t o{};
      o.utime = clock += 10000;
      o.pose =
          make_pose(kStart, Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())));
      bus.lcm().publish(channels::kOdometry, &o);
      bus.drain();
    }
  }
  template <class Msg>
  void send(const std::string& channel, const Msg& msg) {
    bus.lcm().publish(channel, &msg);
    bus.drain();
  }
  void send_mission(double max_velocity_mps, double max_yaw_rate_rad_s = 2,
                    double swarm_clearance_m = 0.7) {
    mission_v3_t m{};
    m.utime = clock;
    m.goal[0] = 6;
    m.goal_tolerance_m = 0.5;
    m.max_velocity_mps = max_velocity_mps;
    m.max_acceleration_mps2 = 2;
    m.max_yaw_rate_rad_s = max_yaw_rate_rad_s;
    m.swarm_clearance_m = swarm_clearance_m;
    send(channels::kMission, m);
  }
  // Wide open: free space 5 m round the drone, so the margin is generous at 1 m/s.
  void send_world() {
    send(channels::kLocalMap,
         map_of(grid({-5, -5, 0}, {100, 100, 20}), [](const Eigen::Vector3d& c) {
           return c.z() < 0.1 ? CellState::kOccupied : CellState::kFree;
         }).to_message(clock));
    send(channels::kTrajectory, straight(kStart, {0.2, 0, 0}, 30, clock).to_message(clock, 1));
    send(channels::kTracks, track_list(clock, {}));
  }
  void send_good_inputs() {
    send_mission(1.0);
    send_world();
  }

  Bus bus{"memq://"};
  YawPlannerModule module;
  Outputs out;
  int64_t clock = kStartUtime;
};

}  // namespace

TEST_F(Shell, WithoutATrajectoryItHoldsTheYawAtTenHertzAndWarnsOnce) {
  fly(1.0, 0.7);
  ASSERT_EQ(out.plans.size(), 10u);
  for (const yaw_plan_t& p : out.plans) {
    EXPECT_EQ(p.mode, yaw_plan_t::MODE_TRACKING);
    EXPECT_EQ(p.num_steps, 13);
    for (double y : p.yaw) EXPECT_NEAR(y, 0.7, 1e-12);
  }
  EXPECT_EQ(module.status().warnings, 1);  // once per change, not per cycle
  EXPECT_NE(module.status().last_error.find("no trajectory"), std::string::npos);
  EXPECT_TRUE(out.requests.empty());
}

TEST_F(Shell, GoodInputExploresAndReportsTheMargin) {
  send_good_inputs();
  fly(0.5, 0.0);
  ASSERT_FALSE(out.plans.empty());
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_EXPLORING);
  EXPECT_GT(out.plans.back().safety_margin_s, 1.2 * M_PI / 2 + 0.1);
  EXPECT_GT(out.plans.back().safe_time_s, 0);
  EXPECT_TRUE(out.requests.empty());
  EXPECT_EQ(module.status().messages_rejected, 0);
}

// The process as it flies by default: the watch on.
class WatchingShell : public Shell {
 protected:
  WatchingShell() : Shell(Params{}) {}
};

TEST_F(WatchingShell, UnderATightMarginTheWatchLooksRound) {
  // Between walls 1 m either side the margin is tight: where the paper's planner would track,
  // the watch looks round first (nothing round the drone was seen yet), and says so.
  send_mission(1.0);
  send(channels::kLocalMap,
       map_of(grid({-5, -5, 0}, {100, 100, 20}), [](const Eigen::Vector3d& c) {
         return c.z() < 0.1 || std::abs(c.y()) > 1.0 ? CellState::kOccupied : CellState::kFree;
       }).to_message(clock));
  send(channels::kTrajectory, straight(kStart, {1, 0, 0}, 30, clock).to_message(clock, 1));
  send(channels::kTracks, track_list(clock, {}));
  fly(0.2, 0.0);
  ASSERT_FALSE(out.plans.empty());
  EXPECT_LT(out.plans.front().safety_margin_s, 1.2 * M_PI / 2);
  EXPECT_EQ(out.plans.front().mode, yaw_plan_t::MODE_WATCHING);
  EXPECT_EQ(module.status().messages_rejected, 0);
}

TEST_F(WatchingShell, AGenerousMarginIsAlg1s) {
  send_good_inputs();
  fly(0.5, 0.0);
  ASSERT_FALSE(out.plans.empty());
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_EXPLORING);
}

TEST_F(Shell, TheMarginIsJudgedAtTheMissionsSpeedLimit) {
  send_world();
  fly(0.3, 0.0);
  // No mission yet: no speed to judge the margin at, so no margin.
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_TRACKING);
  EXPECT_EQ(out.plans.back().safety_margin_s, 0);
  EXPECT_NE(module.status().last_error.find("no mission"), std::string::npos);
  send_mission(std::nan(""));
  EXPECT_EQ(module.status().messages_rejected, 1);
  // 5 m of free space is 0.25 s at 20 m/s: too little to look away, and a replan is asked for.
  send_mission(20.0);
  fly(0.3, 0.0);
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_TRACKING);
  EXPECT_NEAR(out.plans.back().safety_margin_s, 0.24, 0.03);
  ASSERT_FALSE(out.requests.empty());
  EXPECT_EQ(out.requests.back().reasons, replan_request_t::REASON_SAFETY_MARGIN);
  send_mission(1.0);
  send_world();  // the first map is about to be too old
  fly(0.5, 0.0);
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_EXPLORING);
}

TEST_F(Shell, TheYawRateLimitAndCsAreTheMissions) {
  auto fastest_turn = [&] {
    double fastest = 0;
    for (const yaw_plan_t& p : out.plans) {
      for (double rate : p.yaw_rate) fastest = std::max(fastest, std::abs(rate));
    }
    return fastest;
  };
  // At 20 m/s the margin is tight: the camera turns back to the heading, at the limit.
  send_mission(20.0, 1.0, 0.4);
  send_world();
  send(channels::kTrajectory, straight(kStart, {1.0, 0, 0}, 30, clock).to_message(clock, 2));
  fly(0.5, 1.5);
  ASSERT_EQ(out.plans.back().mode, yaw_plan_t::MODE_TRACKING);
  EXPECT_LE(fastest_turn(), 1.0 + 1e-9);
  EXPECT_GT(fastest_turn(), 0.9) << "tracking turns at the mission's limit";
  // A neighbour 0.5 m off is beyond this mission's C_s: no replan for it.
  const auto neighbour_at_half_a_metre = [&] {
    send(channels::kTracks,
         track_list(clock, {track(2, track_t::STATUS_ACTIVE, kStart + Eigen::Vector3d(0.4, 0.3, 0),
                                  Eigen::Vector3d::Zero(), clock)}));
  };
  out.requests.clear();
  neighbour_at_half_a_metre();
  fly(0.2, 0.0);
  for (const replan_request_t& r : out.requests) {
    EXPECT_FALSE(r.reasons & replan_request_t::REASON_NEIGHBOUR_CLOSE);
  }
  send_mission(20.0, 2.0, 0.7);
  neighbour_at_half_a_metre();
  fly(0.2, 0.0);
  ASSERT_FALSE(out.requests.empty());
  EXPECT_TRUE(out.requests.back().reasons & replan_request_t::REASON_NEIGHBOUR_CLOSE);
  out.plans.clear();
  send(channels::kTrajectory, straight(kStart, {0, -1.0, 0}, 30, clock).to_message(clock, 3));
  fly(0.5, 0.0);
  EXPECT_LE(fastest_turn(), 2.0 + 1e-9);
  EXPECT_GT(fastest_turn(), 1.9) << "the new mission's limit holds at once";
}

TEST_F(Shell, EmptyMapIsRejectedAndTheCameraTracks) {
  send(channels::kTrajectory, straight(kStart, {0.5, 0, 0}, 30, clock).to_message(clock, 1));
  local_map_t empty{};
  empty.utime = clock;
  send(channels::kLocalMap, empty);
  EXPECT_EQ(module.status().messages_rejected, 1);
  fly(0.3, 0.4);
  ASSERT_FALSE(out.plans.empty());
  const yaw_plan_t& p = out.plans.back();
  EXPECT_EQ(p.mode, yaw_plan_t::MODE_TRACKING);
  EXPECT_EQ(p.safety_margin_s, 0);
  EXPECT_LT(p.yaw.back(), 0.4);  // turning to the heading, 0
  EXPECT_GE(module.status().warnings, 1);
  EXPECT_NE(module.status().last_error.find("no local map"), std::string::npos);
  // No confirmed free space ahead: replanning is asked for.
  ASSERT_FALSE(out.requests.empty());
  EXPECT_EQ(out.requests.back().reasons, replan_request_t::REASON_SAFETY_MARGIN);
  EXPECT_TRUE(std::isinf(out.requests.back().nearest_neighbour_m));
}

TEST_F(Shell, NonFiniteTracksAreRejectedAndTheCameraTracksUntilGoodOnesCome) {
  send_good_inputs();
  fly(0.3, 0.0);
  ASSERT_EQ(out.plans.back().mode, yaw_plan_t::MODE_EXPLORING);
  track_t bad = track(4, track_t::STATUS_ACTIVE, kStart + Eigen::Vector3d(2, 0, 0),
                      Eigen::Vector3d::Zero(), clock);
  bad.position[1] = std::numeric_limits<double>::quiet_NaN();
  send(channels::kTracks, track_list(clock, {bad}));
  EXPECT_EQ(module.status().messages_rejected, 1);
  const int64_t warnings = module.status().warnings;
  fly(0.3, 0.0);
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_TRACKING);
  EXPECT_EQ(module.status().warnings, warnings + 1);
  EXPECT_NE(module.status().last_error.find("tracks rejected"), std::string::npos);
  send(channels::kTracks,
       track_list(clock, {track(4, track_t::STATUS_ACTIVE, kStart + Eigen::Vector3d(2, 0, 0),
                                Eigen::Vector3d::Zero(), clock)}));
  fly(0.3, 0.0);
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_OBSERVING);
}

TEST_F(Shell, BadOdometryAndTrajectoriesAreRejected) {
  odometry_t o{};
  o.utime = clock + 10000;
  o.pose = make_pose(kStart, Eigen::Quaterniond::Identity());
  o.velocity[0] = std::numeric_limits<double>::infinity();
  send(channels::kOdometry, o);
  trajectory::PolynomialTrajectory::Coefficients c =
      trajectory::PolynomialTrajectory::Coefficients::Zero();
  c(0, 0) = std::nan("");
  send(channels::kTrajectory,
       trajectory::PolynomialTrajectory(clock, {1.0}, {c}).to_message(clock, 1));
  EXPECT_EQ(module.status().messages_rejected, 2);
  EXPECT_TRUE(out.plans.empty());
}

TEST_F(Shell, CloseNeighbourAsksForAReplan) {
  send_good_inputs();
  send(channels::kTracks,
       track_list(clock, {track(2, track_t::STATUS_UNSEEN, kStart + Eigen::Vector3d(0.4, 0.3, 0),
                                Eigen::Vector3d::Zero(), clock - 800000)}));
  fly(0.2, 0.0);
  ASSERT_FALSE(out.requests.empty());
  EXPECT_EQ(out.requests.back().reasons, replan_request_t::REASON_NEIGHBOUR_CLOSE);
  EXPECT_NEAR(out.requests.back().nearest_neighbour_m, 0.5, 1e-9);
  EXPECT_EQ(out.plans.back().mode, yaw_plan_t::MODE_EXPLORING);  // looking for it
}
