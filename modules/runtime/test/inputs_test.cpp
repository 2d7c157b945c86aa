#include "mpcde/runtime/inputs.hpp"

#include "mpcde/runtime/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

using namespace mpcde;

namespace {

odometry_t odometry_at(int64_t utime, const Eigen::Vector3d& position = {1, 2, 1}) {
  odometry_t msg{};
  msg.utime = utime;
  msg.pose = make_pose(position, Eigen::Quaterniond::Identity());
  return msg;
}

mission_v3_t good_mission() {
  mission_v3_t m{};
  m.goal[0] = 5;
  m.goal_tolerance_m = 0.5;
  m.max_velocity_mps = 1;
  m.max_acceleration_mps2 = 2;
  m.max_yaw_rate_rad_s = 2;
  m.swarm_clearance_m = 0.7;
  return m;
}

}  // namespace

TEST(Inputs, OdometryMustBeFiniteAndInTimeOrder) {
  EXPECT_EQ(odometry_problem(odometry_at(1000), 1000), "");
  EXPECT_EQ(odometry_problem(odometry_at(999), 1000), "odometry time went backwards");
  odometry_t bad = odometry_at(2000);
  bad.velocity[2] = std::nan("");
  EXPECT_EQ(odometry_problem(bad, 1000), "non-finite odometry");
  bad = odometry_at(2000);
  bad.pose.orientation[0] = INFINITY;
  EXPECT_EQ(odometry_problem(bad, 1000), "non-finite odometry");
  // Finite but absurd: a stop planned from 1e300 m/s lasted forever (found by fuzzing).
  bad = odometry_at(2000);
  bad.velocity[0] = 1e300;
  EXPECT_NE(odometry_problem(bad, 1000).find("implausible odometry"), std::string::npos);
  bad = odometry_at(2000);
  bad.velocity[1] = -100.5;
  EXPECT_NE(odometry_problem(bad, 1000), "");
  bad.velocity[1] = -99.5;
  EXPECT_EQ(odometry_problem(bad, 1000), "");
  bad.pose.position[2] = 2e5;
  EXPECT_NE(odometry_problem(bad, 1000), "");
}

TEST(Inputs, TheGateRefusesAPositionTheDroneCannotHaveReachedUntilItHolds) {
  OdometryGate gate;
  const Eigen::Vector3d here(1, 2, 1);
  EXPECT_EQ(gate.check(odometry_at(1000000, here)), "");
  // 10 ms later: 100 m/s times 0.01 s plus the 1 m slack is 2 m of reach.
  EXPECT_EQ(gate.check(odometry_at(1010000, here + Eigen::Vector3d(1.9, 0, 0))), "");
  EXPECT_EQ(gate.check(odometry_at(1020000, here)), "");
  // One corrupted position 5 m off is refused; the true one after it is taken.
  EXPECT_NE(gate.check(odometry_at(1030000, here + Eigen::Vector3d(0, 5, 0))).find("jumped"),
            std::string::npos);
  EXPECT_EQ(gate.check(odometry_at(1040000, here)), "");
  // An estimator that relocalised 20 m away: refused four times, followed from the fifth.
  const Eigen::Vector3d there = here + Eigen::Vector3d(0, 20, 0);
  for (int k = 1; k < kOdometryJumpConfirmations; ++k) {
    EXPECT_NE(gate.check(odometry_at(1040000 + 10000 * k, there)), "") << k;
  }
  EXPECT_EQ(gate.check(odometry_at(1040000 + 10000 * kOdometryJumpConfirmations, there)), "");
  EXPECT_EQ(gate.check(odometry_at(1040000 + 10000 * (kOdometryJumpConfirmations + 1), there)), "");
  // Jumps that do not agree with each other never confirm one another.
  const int64_t relocalised = 1040000 + 10000 * (kOdometryJumpConfirmations + 1);
  for (int k = 1; k <= 3 * kOdometryJumpConfirmations; ++k) {
    const Eigen::Vector3d away = there + Eigen::Vector3d(k % 2 ? 50 : -50, 0, 0);
    EXPECT_NE(gate.check(odometry_at(relocalised + 1000 * k, away)), "") << k;
  }
  // After a gap the reach grows with the time, up to 0.1 s of it: 11 m at once, farther only
  // after the confirmations.
  EXPECT_EQ(gate.check(odometry_at(3500000, there + Eigen::Vector3d(10, 0, 0))), "");
  EXPECT_NE(gate.check(odometry_at(6000000, there + Eigen::Vector3d(40, 0, 0))), "");
  // A stamp corrupted 0.4 s ahead does not widen the reach to its position 30 m off, and the true
  // message after it is taken.
  EXPECT_NE(gate.check(odometry_at(6400000, there + Eigen::Vector3d(0, 30, 0))), "");
  EXPECT_EQ(gate.check(odometry_at(6010000, there + Eigen::Vector3d(10, 0, 0))), "");
  // Copies of one corrupted message (the same stamp) confirm nothing.
  for (int k = 0; k < 2 * kOdometryJumpConfirmations; ++k) {
    EXPECT_NE(gate.check(odometry_at(6020000, there + Eigen::Vector3d(0, 30, 0))), "") << k;
  }
  // What odometry_problem() refuses, the gate refuses.
  EXPECT_EQ(gate.check(odometry_at(3400000, there)), "odometry time went backwards");
}

TEST(Inputs, MissionNeedsAFiniteGoalAndPositiveLimits) {
  EXPECT_EQ(mission_problem(good_mission()), "");
  auto broken = [](auto change) {
    mission_v3_t m = good_mission();
    change(m);
    return !mission_problem(m).empty();
  };
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.goal[1] = std::nan(""); }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.max_velocity_mps = 0; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.max_velocity_mps = INFINITY; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.max_acceleration_mps2 = -1; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.goal_tolerance_m = -0.1; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.max_acceleration_mps2 = 1e-300; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.max_velocity_mps = 101; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.goal[0] = 1e6; }));
  EXPECT_FALSE(broken([](mission_v3_t& m) { m.max_velocity_mps = 100; }));
  EXPECT_FALSE(broken([](mission_v3_t& m) { m.max_acceleration_mps2 = 0.001; }));
  EXPECT_FALSE(broken([](mission_v3_t& m) { m.goal_tolerance_m = 0; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.max_yaw_rate_rad_s = 0; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.max_yaw_rate_rad_s = std::nan(""); }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.swarm_clearance_m = -0.7; }));
  EXPECT_TRUE(broken([](mission_v3_t& m) { m.swarm_clearance_m = 1e9; }));
  EXPECT_FALSE(broken([](mission_v3_t& m) { m.max_yaw_rate_rad_s = 100; }));
}

TEST(Inputs, AMissionsGeofenceMustBeAFiniteBoxAroundItsGoal) {
  const auto with_fence = [](Eigen::Vector3d lo, Eigen::Vector3d hi) {
    mission_v3_t m = good_mission();  // goal (5, 0, 0)
    m.has_geofence = true;
    for (int k = 0; k < 3; ++k) m.geofence_min[k] = lo[k], m.geofence_max[k] = hi[k];
    return mission_problem(m);
  };
  EXPECT_EQ(with_fence({-10, -10, -1}, {10, 10, 3}), "");
  EXPECT_EQ(with_fence({-10, -10, 0}, {5, 10, 3}), "");  // the goal on a face
  EXPECT_EQ(with_fence({-10, -10, -1}, {4, 10, 3}), "mission with its goal outside its geofence");
  EXPECT_EQ(with_fence({-10, -10, -1}, {10, -10, 3}),
            "mission with an empty geofence (its least corner not below its greatest)");
  EXPECT_EQ(with_fence({-10, std::nan(""), -1}, {10, 10, 3}),
            "mission with a non-finite or implausible geofence");
  EXPECT_EQ(with_fence({-10, -10, -1}, {10, 10, 1e6}),
            "mission with a non-finite or implausible geofence");
  // Not read without has_geofence.
  mission_v3_t m = good_mission();
  m.geofence_min[0] = std::nan("");
  EXPECT_EQ(mission_problem(m), "");
}

TEST(Inputs, RateScheduleHoldsItsRateOnAFasterJitteryInputAndRestartsAfterAGap) {
  RateSchedule schedule(10);
  std::vector<int64_t> fired;
  // 15 Hz images, each up to 3 ms late: a 10 Hz output comes every one or two images.
  for (int k = 0; k < 30; ++k) {
    const int64_t utime = k * 66667 + (k % 3) * 1000;
    if (schedule.due(utime)) fired.push_back(utime);
  }
  ASSERT_EQ(fired.size(), 20u);  // 2 s of input
  for (std::size_t k = 1; k < fired.size(); ++k) {
    EXPECT_LE(fired[k] - fired[k - 1], 2 * 66667 + 3000);
  }
  // After a 5 s gap the schedule starts from the input instead of firing to catch up.
  const int64_t after_gap = 7000000;
  EXPECT_TRUE(schedule.due(after_gap));
  EXPECT_FALSE(schedule.due(after_gap + 66667));
  EXPECT_TRUE(schedule.due(after_gap + 100000));
  EXPECT_THROW(RateSchedule(0), std::invalid_argument);
}
