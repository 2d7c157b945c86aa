#include "mpcde/traj_optimizer/traj_optimizer_module.hpp"

#include "mpcde/local_map/local_map.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mpcde;
using traj_optimizer::PlanOutcome;
using trajectory::PolynomialTrajectory;

namespace {

struct Recorder {
  std::vector<polynomial_trajectory_t> trajectories;
  std::vector<shared_trajectory_t> shared;
  void on_trajectory(const lcm::ReceiveBuffer*, const std::string&, const polynomial_trajectory_t* m) {
    trajectories.push_back(*m);
  }
  void on_shared(const lcm::ReceiveBuffer*, const std::string&, const shared_trajectory_t* m) {
    shared.push_back(*m);
  }
  PolynomialTrajectory last() const {
    std::string why;
    return *PolynomialTrajectory::from_message(trajectories.back(), &why);
  }
};

// A 10 m x 6 m x 3 m window at 0.2 m around the start, all observed free but for one pillar.
local_map_t map_with_pillar(int64_t utime, const Eigen::Vector2d& pillar, double radius) {
  local_map::GridGeometry g;
  g.origin = Eigen::Vector3d(-1, -3, 0);
  g.resolution = 0.2;
  g.size = Eigen::Vector3i(50, 30, 15);
  std::vector<local_map::CellState> cells(std::size_t(g.cell_count()), local_map::CellState::kFree);
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d c = g.centre_of({i, j, k});
        if ((c.head<2>() - pillar).norm() <= radius) {
          cells[std::size_t(g.index({i, j, k}))] = local_map::CellState::kOccupied;
        }
      }
    }
  }
  return local_map::encode_local_map(g, cells, utime);
}

odometry_t odometry(int64_t utime, const Eigen::Vector3d& p, const Eigen::Vector3d& v = Eigen::Vector3d::Zero()) {
  odometry_t o{};
  o.utime = utime;
  o.pose = make_pose(p, Eigen::Quaterniond::Identity());
  for (int a = 0; a < 3; ++a) o.velocity[a] = v[a];
  return o;
}

mission_v3_t mission(int64_t utime, const Eigen::Vector3d& goal, double swarm_clearance_m = 0.7) {
  mission_v3_t m{};
  m.utime = utime;
  for (int a = 0; a < 3; ++a) m.goal[a] = goal[a];
  m.goal_tolerance_m = 0.2;
  m.max_velocity_mps = 1.5;
  m.max_acceleration_mps2 = 2.0;
  m.max_yaw_rate_rad_s = 2.0;
  m.swarm_clearance_m = swarm_clearance_m;
  return m;
}

track_list_t one_track(int64_t utime, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                       int8_t status = track_t::STATUS_ACTIVE) {
  track_t t{};
  t.id = 7;
  t.status = status;
  for (int a = 0; a < 3; ++a) {
    t.position[a] = p[a];
    t.velocity[a] = v[a];
  }
  for (int i = 0; i < 6; ++i) t.covariance[7 * i] = 0.01;
  t.last_seen_utime = utime;
  t.hits = 20;
  track_list_t list{};
  list.utime = utime;
  set_array(list.tracks, list.num_tracks, {t});
  return list;
}

class TrajOptimizerTest : public ::testing::Test {
 protected:
  explicit TrajOptimizerTest(traj_optimizer::Params params = {})
      : module(ModuleContext{bus, 1}, params) {
    bus.lcm().subscribe(channels::kTrajectory, &Recorder::on_trajectory, &recorder);
    bus.lcm().subscribe(channels::kSwarmTrajectoryOut, &Recorder::on_shared, &recorder);
  }
  template <class Msg>
  void send(const std::string& channel, const Msg& msg) {
    bus.lcm().publish(channel, &msg);
    bus.drain();
  }
  // Odometry that follows the last published trajectory from FROM to TO (us), at 100 Hz.
  void fly_along(int64_t from, int64_t to) {
    for (int64_t t = from; t <= to; t += 10000) {
      const auto s = recorder.last().at_utime(t);
      send(channels::kOdometry, odometry(t, s.position, s.velocity));
    }
  }

  Bus bus{"memq://"};
  Recorder recorder;
  traj_optimizer::TrajOptimizerModule module;
};

const Eigen::Vector3d kStart(0, 0, 1);

}  // namespace

TEST_F(TrajOptimizerTest, PlansToTheGoalAroundThePillarAndEndsThereAtRest) {
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 0.1}, 0.3));
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {5, 0, 1}));
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  ASSERT_NE(module.last_plan(), nullptr);
  EXPECT_FALSE(is_stop(module.last_plan()->outcome)) << module.last_plan()->reason;
  EXPECT_TRUE(module.last_plan()->reaches_goal);
  const PolynomialTrajectory t = recorder.last();
  EXPECT_EQ(t.start_utime(), 1000000 + 50000);  // the start lead
  EXPECT_LT((t.at(0).position - kStart).norm(), 1e-9);
  const auto end = t.at(t.duration());
  EXPECT_LT((end.position - Eigen::Vector3d(5, 0, 1)).norm(), 1e-6);
  EXPECT_LT(end.velocity.norm(), 1e-6);
  for (double s = 0; s <= t.duration(); s += 0.01) {
    EXPECT_GT((t.at(s).position.head<2>() - Eigen::Vector2d(2.5, 0.1)).norm(), 0.3 + 0.3);
  }
  // Heading for the goal: no periodic replans, only the requested one.
  fly_along(1010000, 2000000);
  EXPECT_EQ(recorder.trajectories.size(), 1u);
  replan_request_t request{};
  request.utime = 2000000;
  request.reasons = replan_request_t::REASON_SAFETY_MARGIN;
  send(channels::kReplanRequest, request);
  ASSERT_EQ(recorder.trajectories.size(), 2u);
  EXPECT_EQ(recorder.trajectories.back().trajectory_id, 2);
  EXPECT_EQ(module.status().messages_rejected, 0);
}

TEST_F(TrajOptimizerTest, ReplansPeriodicallyTowardsAFarGoalContinuingTheTrajectory) {
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 0.1}, 0.3));
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {20, 0, 1}));
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  EXPECT_FALSE(module.last_plan()->reaches_goal);
  const PolynomialTrajectory first = recorder.last();
  send(channels::kLocalMap, map_with_pillar(1400000, {2.5, 0.1}, 0.3));
  fly_along(1010000, 1500000);
  ASSERT_EQ(recorder.trajectories.size(), 2u);  // after replan_period_s
  const PolynomialTrajectory second = recorder.last();
  EXPECT_EQ(second.start_utime(), 1500000 + 50000);
  const auto before = first.at_utime(second.start_utime()), after = second.at(0);
  EXPECT_LT((before.position - after.position).norm(), 1e-9);
  EXPECT_LT((before.velocity - after.velocity).norm(), 1e-9);
  EXPECT_LT((before.acceleration - after.acceleration).norm(), 1e-9);
}

TEST_F(TrajOptimizerTest, ReplansWhenAPredictedNeighbourCrossesTheTrajectory) {
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 2.5}, 0.3));
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {6, 0, 1}));
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  // Hovering at the point our trajectory passes at t = 2 s after the start.
  const Eigen::Vector3d in_the_way = recorder.last().at(2.0).position;
  send(channels::kTracks, one_track(1020000, in_the_way, Eigen::Vector3d::Zero()));
  ASSERT_EQ(recorder.trajectories.size(), 2u);
  ASSERT_FALSE(is_stop(module.last_plan()->outcome)) << module.last_plan()->reason;
  const PolynomialTrajectory t = recorder.last();
  for (double s = 0; s <= t.duration(); s += 0.01) {
    EXPECT_GE(traj_optimizer::ellipsoidal_distance(t.at(s).position, in_the_way, 4.0), 0.7);
  }
  // The new plan holds against the same prediction: no further replan.
  send(channels::kTracks, one_track(1040000, in_the_way, Eigen::Vector3d::Zero()));
  EXPECT_EQ(recorder.trajectories.size(), 2u);
  // Unseen for t_hold, the same neighbour needs 1.2 C_s: the plan no longer holds.
  send(channels::kTracks, one_track(1060000, in_the_way, Eigen::Vector3d::Zero(), track_t::STATUS_UNSEEN));
  ASSERT_EQ(recorder.trajectories.size(), 3u);
  const PolynomialTrajectory wider = recorder.last();
  for (double s = 0; s <= wider.duration(); s += 0.01) {
    EXPECT_GE(traj_optimizer::ellipsoidal_distance(wider.at(s).position, in_the_way, 4.0), 0.84);
  }
}

TEST_F(TrajOptimizerTest, KeepsTheMissionsClearanceAndReplansWhenItChanges) {
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 2.5}, 0.3));
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {6, 0, 1}, 1.0));
  const Eigen::Vector3d in_the_way = recorder.last().at(2.0).position;
  send(channels::kTracks, one_track(1020000, in_the_way, Eigen::Vector3d::Zero()));
  ASSERT_EQ(recorder.trajectories.size(), 2u);
  ASSERT_FALSE(is_stop(module.last_plan()->outcome)) << module.last_plan()->reason;
  auto least_distance = [&] {
    const PolynomialTrajectory t = recorder.last();
    double least = 1e9;
    for (double s = 0; s <= t.duration(); s += 0.01) {
      least = std::min(least, traj_optimizer::ellipsoidal_distance(t.at(s).position, in_the_way, 4.0));
    }
    return least;
  };
  EXPECT_GE(least_distance(), 1.0);
  send(channels::kMission, mission(1030000, {6, 0, 1}, 1.3));
  ASSERT_EQ(recorder.trajectories.size(), 3u) << "a new C_s is a new mission";
  EXPECT_GE(least_distance(), 1.3);
  send(channels::kMission, mission(1040000, {6, 0, 1}, 1.3));
  EXPECT_EQ(recorder.trajectories.size(), 3u) << "the same mission again is no reason to replan";
}

TEST_F(TrajOptimizerTest, HoversWithAClearStatusOnANonFiniteGoal) {
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {std::nan(""), 0, 1}));
  EXPECT_EQ(module.status().messages_rejected, 1);
  EXPECT_NE(module.status().last_error.find("MISSION: mission with a non-finite or implausible goal"), std::string::npos)
      << module.status().last_error;
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  EXPECT_EQ(module.last_plan()->outcome, PlanOutcome::kBraking);
  const PolynomialTrajectory hover = recorder.last();
  EXPECT_LT((hover.at(hover.duration()).position - kStart).norm(), 1e-9);
  EXPECT_LT(hover.at(0).velocity.norm() + hover.at(hover.duration()).velocity.norm(), 1e-9);
}

TEST_F(TrajOptimizerTest, ApproachesAGoalTheMapHoldsBlockedAndSaysSo) {
  // The goal in a pillar of radius 0.5 m: the plan ends at rest where the obstacle clearance
  // (0.4 m) allows, and the status says why it does not reach the goal.
  send(channels::kLocalMap, map_with_pillar(1000000, {4, 0}, 0.5));
  send(channels::kOdometry, odometry(1000000, kStart, {0.5, 0, 0}));
  send(channels::kMission, mission(1000000, {4, 0, 1}));
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  EXPECT_FALSE(is_stop(module.last_plan()->outcome)) << module.last_plan()->reason;
  EXPECT_FALSE(module.last_plan()->reaches_goal);
  EXPECT_NE(module.status().last_error.find("goal blocked in the map: approaching the nearest free point"),
            std::string::npos)
      << module.status().last_error;
  const PolynomialTrajectory approach = recorder.last();
  const auto end = approach.at(approach.duration());
  EXPECT_LT(end.velocity.norm(), 1e-6);
  // The map's pillar reaches 0.6 m from its centre (whole 0.2 m cells); 0.4 m clear of that.
  EXPECT_GT((end.position.head<2>() - Eigen::Vector2d(4, 0)).norm(), 0.95);
  EXPECT_LT((end.position - Eigen::Vector3d(4, 0, 1)).norm(), 1.6) << end.position.transpose();
}

TEST_F(TrajOptimizerTest, HoversWithAClearStatusOnAnEmptyMap) {
  local_map_t empty{};
  empty.utime = 1000000;
  empty.resolution_m = 0.1;
  send(channels::kLocalMap, empty);
  EXPECT_EQ(module.status().messages_rejected, 1);
  EXPECT_NE(module.status().last_error.find("LOCAL_MAP: empty local map"), std::string::npos)
      << module.status().last_error;
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {5, 0, 1}));
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  EXPECT_EQ(module.last_plan()->outcome, PlanOutcome::kBraking);
  EXPECT_EQ(module.last_plan()->reason, "no local map");
  const PolynomialTrajectory hover = recorder.last();
  EXPECT_LT((hover.at(hover.duration()).position - kStart).norm(), 1e-9);
}

class SharedTrajectoriesTest : public TrajOptimizerTest {
 protected:
  static traj_optimizer::Params shared() {
    traj_optimizer::Params p;
    p.neighbour_source = "shared";
    return p;
  }
  SharedTrajectoriesTest() : TrajOptimizerTest(shared()) {}
};

TEST_F(SharedTrajectoriesTest, AvoidsReceivedTrajectoriesAndBroadcastsItsOwn) {
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 2.5}, 0.3));
  // Drone 2 hovers on our straight line; our own echo, hovering at our goal, is ignored.
  PolynomialTrajectory::Coefficients hold = PolynomialTrajectory::Coefficients::Zero();
  hold.col(0) = Eigen::Vector3d(3, 0, 1);
  shared_trajectory_t other{};
  other.utime = 1000000;
  other.sender_id = 2;
  other.trajectory = PolynomialTrajectory(1000000, {10.0}, {hold}).to_message(1000000, 1);
  send(channels::kSwarmTrajectoryIn, other);
  other.sender_id = 1;
  hold.col(0) = Eigen::Vector3d(6, 0, 1);
  other.trajectory = PolynomialTrajectory(1000000, {10.0}, {hold}).to_message(1000000, 1);
  send(channels::kSwarmTrajectoryIn, other);
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {6, 0, 1}));
  ASSERT_EQ(recorder.shared.size(), 1u);
  EXPECT_EQ(recorder.shared.back().sender_id, 1);
  ASSERT_FALSE(is_stop(module.last_plan()->outcome)) << module.last_plan()->reason;
  EXPECT_TRUE(module.last_plan()->reaches_goal);
  const PolynomialTrajectory t = recorder.last();
  for (double s = 0; s <= t.duration(); s += 0.01) {
    EXPECT_GE(traj_optimizer::ellipsoidal_distance(t.at(s).position, {3, 0, 1}, 4.0), 0.7);
  }
}

TEST_F(SharedTrajectoriesTest, KeepsTrajectoriesOfAtMostMaxSharedSendersAndCountsTheRest) {
  // A flood of sender ids, each hovering far off: the first max_shared_senders are kept (a
  // newer trajectory of a known sender still replaces its own), every further sender rejected.
  const int cap = traj_optimizer::Params{}.max_shared_senders;
  PolynomialTrajectory::Coefficients hold = PolynomialTrajectory::Coefficients::Zero();
  hold.col(0) = Eigen::Vector3d(50, 50, 1);
  shared_trajectory_t other{};
  other.utime = 1000000;
  other.trajectory = PolynomialTrajectory(1000000, {10.0}, {hold}).to_message(1000000, 1);
  for (int sender = 2; sender < 2 + cap + 10; ++sender) {
    other.sender_id = sender;
    send(channels::kSwarmTrajectoryIn, other);
  }
  EXPECT_EQ(module.status().messages_rejected, 10);
  other.sender_id = 2;
  send(channels::kSwarmTrajectoryIn, other);
  EXPECT_EQ(module.status().messages_rejected, 10) << "a kept sender's newer trajectory is taken";
  // Drone 3, one of those kept, now hovers on our straight line: it is avoided.
  hold.col(0) = Eigen::Vector3d(3, 0, 1);
  other.sender_id = 3;
  other.trajectory = PolynomialTrajectory(1000000, {10.0}, {hold}).to_message(1000000, 1);
  send(channels::kSwarmTrajectoryIn, other);
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 2.5}, 0.3));
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {6, 0, 1}));
  ASSERT_FALSE(is_stop(module.last_plan()->outcome)) << module.last_plan()->reason;
  const PolynomialTrajectory t = recorder.last();
  for (double s = 0; s <= t.duration(); s += 0.01) {
    EXPECT_GE(traj_optimizer::ellipsoidal_distance(t.at(s).position, {3, 0, 1}, 4.0), 0.7);
  }
}

TEST_F(TrajOptimizerTest, PlansAsSoonAsTheFirstMapArrivesAfterHovering) {
  send(channels::kOdometry, odometry(1000000, kStart));
  send(channels::kMission, mission(1000000, {5, 0, 1}));
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  EXPECT_EQ(module.last_plan()->reason, "no local map");
  send(channels::kLocalMap, map_with_pillar(1100000, {2.5, 0.1}, 0.3));
  ASSERT_EQ(recorder.trajectories.size(), 2u);
  EXPECT_EQ(module.last_plan()->outcome, PlanOutcome::kOptimised);
  // A map older than map_timeout_s is not flown with.
  for (const int64_t t : {1500000, 1900000, 2200000}) send(channels::kOdometry, odometry(t, kStart));
  send(channels::kReplanRequest, replan_request_t{2200000, replan_request_t::REASON_NEIGHBOUR_CLOSE, 0, 0.5});
  EXPECT_EQ(module.last_plan()->outcome, PlanOutcome::kBraking);
  EXPECT_NE(module.last_plan()->reason.find("older than"), std::string::npos);
}

TEST_F(TrajOptimizerTest, ABrakeOnceBegunIsFlownToItsEndWhileNoPlanIsFound) {
  // No map, so no plan: a straight brake from 1.5 m/s. Replanned from each new state, the stop
  // would begin gently again every time and its end move on with the drone.
  send(channels::kOdometry, odometry(1000000, kStart, {1.5, 0, 0}));
  send(channels::kMission, mission(1000000, {8, 0, 1}, 1.0));
  ASSERT_EQ(recorder.trajectories.size(), 1u);
  ASSERT_EQ(module.last_plan()->outcome, PlanOutcome::kBraking);
  const PolynomialTrajectory brake = recorder.last();
  const Eigen::Vector3d stop = brake.at(brake.duration()).position;
  ASSERT_GT((stop - kStart).norm(), 0.3);
  // The drone follows it; each cycle asks again and gets the same stop, sent again.
  for (int k = 1; k <= 5; ++k) {
    const int64_t now = 1000000 + k * 100000;
    const auto state = brake.at_utime(now);
    send(channels::kOdometry, odometry(now, state.position, state.velocity));
    send(channels::kReplanRequest, replan_request_t{now, replan_request_t::REASON_SAFETY_MARGIN, 0, 0.5});
    ASSERT_EQ(recorder.trajectories.size(), std::size_t(1 + k));
    EXPECT_EQ(module.last_plan()->outcome, PlanOutcome::kBraking);
    const PolynomialTrajectory again = recorder.last();
    EXPECT_EQ(again.start_utime(), brake.start_utime());
    EXPECT_LT((again.at(again.duration()).position - stop).norm(), 1e-9) << "cycle " << k;
  }
  // Once it has ended, a new stop holds the drone where it is: no expired trajectory is sent.
  const int64_t after = brake.end_utime() + 100000;
  send(channels::kOdometry, odometry(after, stop));
  send(channels::kReplanRequest, replan_request_t{after, replan_request_t::REASON_SAFETY_MARGIN, 0, 0.5});
  EXPECT_EQ(module.last_plan()->outcome, PlanOutcome::kBraking);
  EXPECT_GT(recorder.last().end_utime(), after);
  EXPECT_LT((recorder.last().at_utime(after).position - stop).norm(), 1e-9);
  // A plan found ends it.
  send(channels::kLocalMap, map_with_pillar(after, {6, 3}, 0.3));
  EXPECT_EQ(module.last_plan()->outcome, PlanOutcome::kOptimised) << module.last_plan()->reason;
  EXPECT_NE(recorder.last().start_utime(), brake.start_utime());
}

TEST_F(TrajOptimizerTest, PlansWithinTheMissionsGeofence) {
  // The fence 0.9 m right of the line leaves 0.7 m beside the pillar on that side, less than two
  // obstacle clearances: the plan passes the pillar on its left and keeps 0.4 m from the fence.
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 0.1}, 0.3));
  send(channels::kOdometry, odometry(1000000, kStart));
  mission_v3_t fenced = mission(1000000, {5, 0, 1});
  fenced.has_geofence = true;
  const double lo[3] = {-1, -0.9, 0}, hi[3] = {6, 3, 3};
  for (int a = 0; a < 3; ++a) fenced.geofence_min[a] = lo[a], fenced.geofence_max[a] = hi[a];
  send(channels::kMission, fenced);
  ASSERT_NE(module.last_plan(), nullptr);
  ASSERT_FALSE(is_stop(module.last_plan()->outcome)) << module.last_plan()->reason;
  const PolynomialTrajectory t = recorder.last();
  for (double s = 0; s <= t.duration(); s += 0.01) EXPECT_GE(t.at(s).position.y(), -0.9 + 0.4 - 0.02);
  double y_at_pillar = 0;
  for (double s = 0; s <= t.duration(); s += 0.01) {
    if (std::abs(t.at(s).position.x() - 2.5) < 0.05) y_at_pillar = t.at(s).position.y();
  }
  EXPECT_GT(y_at_pillar, 0.4 + 0.4 - 0.02);
}

TEST_F(TrajOptimizerTest, BrakesOutsideTheGeofenceAndSaysSo) {
  send(channels::kLocalMap, map_with_pillar(1000000, {2.5, 2.5}, 0.3));
  send(channels::kOdometry, odometry(1000000, kStart, {0.5, 0, 0}));
  mission_v3_t fenced = mission(1000000, {5, 1, 1});
  fenced.has_geofence = true;
  const double lo[3] = {1, -1, 0}, hi[3] = {6, 3, 3};  // the start, x = 0, is behind it
  for (int a = 0; a < 3; ++a) fenced.geofence_min[a] = lo[a], fenced.geofence_max[a] = hi[a];
  send(channels::kMission, fenced);
  ASSERT_NE(module.last_plan(), nullptr);
  EXPECT_TRUE(is_stop(module.last_plan()->outcome));
  EXPECT_EQ(module.last_plan()->reason, "outside the mission's geofence");
  EXPECT_NE(module.status().last_error.find("outside the mission's geofence"), std::string::npos)
      << module.status().last_error;
}
