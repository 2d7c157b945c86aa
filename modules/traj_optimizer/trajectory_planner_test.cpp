#include "mpcde/traj_optimizer/test_support.hpp"
#include "mpcde/traj_optimizer/trajectory_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mpcde::traj_optimizer;
using namespace test_support;

namespace {

// Straight flight from (0, 0, 1) at VELOCITY (m/s) for DURATION s, one piece.
mpcde::trajectory::PolynomialTrajectory straight_flight(const Eigen::Vector3d& velocity,
                                                        double duration) {
  mpcde::trajectory::PolynomialTrajectory::Coefficients c =
      mpcde::trajectory::PolynomialTrajectory::Coefficients::Zero();
  c.col(0) = Eigen::Vector3d(0, 0, 1);
  c.col(1) = velocity;
  return mpcde::trajectory::PolynomialTrajectory(0, {duration}, {c});
}

}  // namespace

TEST(TrajectoryPlanner, KeepsSwarmClearanceFromACrossingNeighbour) {
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  TrajectoryPlanner planner{PlannerParams{}};
  const Eigen::Vector3d goal(8, 0, 1);
  const PlanResult alone = planner.plan(request_to(goal, open, 1.5, 2.0));
  ASSERT_EQ(alone.outcome, PlanOutcome::kOptimised);
  // A neighbour crossing our straight line where we would be at t = 3 s, at 1 m/s, sideways.
  const Eigen::Vector3d meeting = alone.trajectory.at(3.0).position;
  const std::vector<PredictedNeighbour> crossing = {PredictedNeighbour::constant_velocity(
      meeting - Eigen::Vector3d(0, 3, 0), Eigen::Vector3d(0, 1, 0), 0.0, 100, 0.7)};
  ASSERT_LT(measure(alone.trajectory, open, crossing).min_neighbour, 0.1);

  PlanRequest request = request_to(goal, open, 1.5, 2.0);
  request.neighbours = crossing;
  const PlanResult avoiding = planner.plan(request);
  ASSERT_FALSE(is_stop(avoiding.outcome)) << avoiding.reason;
  const Measured m = measure(avoiding.trajectory, open, crossing);
  EXPECT_GE(m.min_neighbour, 0.7);
  EXPECT_LE(m.max_speed, 1.05 * 1.5);
  EXPECT_LE(m.max_accel, 1.05 * 2.0);
  EXPECT_TRUE(avoiding.reaches_goal);
}

TEST(TrajectoryPlanner, StopsToTheSideOfANeighbourComingStraightAtIt) {
  // Hovering with a pillar 0.9 m to the left while a neighbour comes straight at it at 1 m/s:
  // the stop that plan() falls back on when it finds no plan.
  const PillarField map(test_support::make_window({-3, -3, 0}, {3, 3, 3}, 0.1),
                        {{Eigen::Vector2d(0, 0.9), 0.2}});
  PlanRequest request = request_to({10, 0, 1}, map, 1.0, 2.0);
  request.neighbours = {PredictedNeighbour::constant_velocity({-1.5, 0, 1}, {1, 0, 0}, 0.0, 2.0, 0.7)};
  const PlanResult evading = TrajectoryPlanner{PlannerParams{}}.stop(request, "test");
  ASSERT_EQ(evading.outcome, PlanOutcome::kEvading) << evading.reason;
  EXPECT_EQ(evading.reason, "test; stepping aside from a neighbour");
  EXPECT_FALSE(evading.reaches_goal);

  PlannerParams straight;
  straight.evasion_distance = 0;
  const PlanResult braking = TrajectoryPlanner{straight}.stop(request, "test");
  ASSERT_EQ(braking.outcome, PlanOutcome::kBraking) << braking.reason;
  PlanRequest alone = request;
  alone.neighbours.clear();
  EXPECT_EQ(TrajectoryPlanner{PlannerParams{}}.stop(alone, "test").outcome, PlanOutcome::kBraking);

  // Over the two seconds the neighbour needs to pass, at rest after each stop ends.
  auto least_distance = [&](const mpcde::trajectory::PolynomialTrajectory& t) {
    double d = 1e9;
    for (double s = 0; s <= 2.0; s += 1e-3) {
      d = std::min(d, ellipsoidal_distance(t.at(std::min(s, t.duration())).position,
                                           request.neighbours[0].position_at(s, nullptr), 4.0));
    }
    return d;
  };
  EXPECT_LT(least_distance(braking.trajectory), 0.1);
  EXPECT_GE(least_distance(evading.trajectory), 0.7);
  const Measured m = measure(evading.trajectory, map);
  EXPECT_GE(m.min_obstacle, kClearance);  // away from the pillar on the left, not into it
  EXPECT_LE(m.max_accel, 2.0 * (1 + 1e-4));
  EXPECT_LE(m.max_speed, 1.0 * (1 + 1e-4));
  const auto end = evading.trajectory.at(evading.trajectory.duration());
  EXPECT_LT(end.position.y(), -0.4);
  EXPECT_LT(end.velocity.norm(), 1e-9);
}

TEST(TrajectoryPlanner, FliesAnOptimumThatIsTooFastOnlyMoreSlowly) {
  // Without the speed penalty the optimum runs over the speed limit, in open space.
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  const PlanRequest request = request_to({10, 0, 1}, open, 1.0, 2.0);
  PlannerParams params;
  params.weights.velocity = 0;
  params.retries = 0;
  params.max_time_stretch = 5;  // it runs at about 3.5 m/s
  const PlanResult slower = TrajectoryPlanner{params}.plan(request);
  ASSERT_EQ(slower.outcome, PlanOutcome::kRetried) << slower.reason << " " << slower.check.max_speed << " " << slower.check.max_acceleration;
  EXPECT_NE(slower.reason.find("speed"), std::string::npos) << slower.reason;
  EXPECT_NE(slower.reason.find("flown slower"), std::string::npos) << slower.reason;
  EXPECT_TRUE(slower.reaches_goal);
  const Measured m = measure(slower.trajectory, open);
  EXPECT_LE(m.max_speed, 1.05);
  EXPECT_GT(m.max_speed, 0.9);  // slowed to the limit, not far below it
  EXPECT_LE(m.max_accel, 1.05 * 2.0);
  EXPECT_LT((slower.trajectory.at(slower.trajectory.duration()).position -
             Eigen::Vector3d(10, 0, 1)).norm(), 1e-6);

  params.max_time_stretch = 1;
  EXPECT_TRUE(is_stop(TrajectoryPlanner{params}.plan(request).outcome));
}

TEST(TrajectoryCheck, LooksOnlyAsFarAsItsHorizon) {
  // 1 m/s along x for 8 s, through a pillar at x = 5 m (reached at about 4.4 s).
  const PillarField map(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1),
                        {{Eigen::Vector2d(5, 0), 0.2}});
  const mpcde::trajectory::PolynomialTrajectory line = straight_flight({1, 0, 0}, 8.0);
  CheckLimits limits;
  limits.clearances.obstacle = kClearance;
  EXPECT_FALSE(check_trajectory(line, 0, &map, {}, limits).collision_free);
  limits.horizon = 3;
  const CheckReport near = check_trajectory(line, 0, &map, {}, limits);
  EXPECT_TRUE(near.ok()) << near.violation;
  EXPECT_NEAR(near.min_obstacle_distance, 5 - 3 - 0.2, 1e-9);  // at 3 s, the last sample
  EXPECT_FALSE(check_trajectory(line, 2.0, &map, {}, limits).collision_free);  // 2 s to 5 s
}

TEST(TrajectoryCheck, ReportsTheWorstSampleOfTheFirstViolation) {
  // 1 m/s along x past a pillar 0.3 m to the side (surface at y = 0.1 m, 0.1 m from the line).
  const PillarField map(test_support::make_window({-1, -2, 0}, {6, 2, 3}, 0.1),
                        {{Eigen::Vector2d(3, 0.3), 0.2}});
  const mpcde::trajectory::PolynomialTrajectory line = straight_flight({1, 0, 0}, 5.0);
  CheckLimits limits;
  limits.clearances.obstacle = kClearance;
  limits.max_velocity = 2;
  const CheckReport report = check_trajectory(line, 0, &map, {}, limits);
  EXPECT_FALSE(report.collision_free);
  EXPECT_TRUE(report.dynamics_ok);
  // Nearest at x = 3 (0.1 m); the clearance is first crossed where 0.4 m remain, at x = 2.48.
  EXPECT_NEAR(report.min_obstacle_distance, 0.1, 0.01);
  EXPECT_NE(report.violation.find("obstacle distance 0.10 m < 0.40 m at t = 3.00 s (from t = 2.50 s)"),
            std::string::npos)
      << report.violation;
  limits.max_velocity = 0.5;  // now the speed is violated first, from t = 0
  EXPECT_EQ(check_trajectory(line, 0, &map, {}, limits).violation.rfind("speed 1.00 m/s > 0.50 m/s", 0),
            0u);
}

TEST(TrajectoryCheck, AllowsOnlyTheSlackNearerThanTheClearanceOrTheStartNeverBelowTheFloor) {
  // A drone START_DISTANCE from a pillar's surface flies straight at it (SPEED > 0, m/s) or away
  // from it for T s.
  auto report = [](double start_distance, double t, const CheckLimits& limits,
                   double speed = 0.1) {
    const PillarField map(test_support::make_window({-2, -2, 0}, {2, 2, 3}, 0.1),
                          {{Eigen::Vector2d(0, start_distance + 0.2), 0.2}});
    return check_trajectory(straight_flight({0, speed, 0}, t), 0, &map, {}, limits);
  };
  CheckLimits limits = PlannerParams{}.collision_limits();  // the planner's: slack 2 cm, floor 0.25 m
  ASSERT_EQ(limits.clearances.obstacle, kClearance);
  EXPECT_TRUE(report(0.35, 0.1, limits).ok());             // 1 cm nearer
  EXPECT_FALSE(report(0.35, 0.3, limits).collision_free);  // 3 cm nearer
  EXPECT_FALSE(report(0.26, 0.15, limits).collision_free); // 1.5 cm, but below the floor
  EXPECT_FALSE(report(0.2, 0.05, limits).collision_free);  // under the floor: no nearer at all
  EXPECT_TRUE(report(0.2, 0.5, limits, -0.1).ok());        // ... but it may move away
  EXPECT_TRUE(report(0.45, 0.6, limits).ok());             // 0.39 m: within the slack of 0.4
  EXPECT_FALSE(report(0.45, 0.8, limits).collision_free);  // 0.37 m: beyond it
  limits.obstacle_slack = 0;
  EXPECT_FALSE(report(0.35, 0.1, limits).collision_free);  // no slack: not even 1 cm nearer
}

TEST(TrajectoryPlanner, TakesTheLocalTargetOnTheLineToAGoalBeyondTheWindow) {
  // The goal 22 m ahead and 1.6 m to the side, the window 11 m deep: the plan ends where the
  // straight line to the goal leaves the window (y = 0.76 m at its far edge less the margin), not
  // level with the goal's side offset, which would turn the drone across a neighbour abreast.
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  TrajectoryPlanner planner{PlannerParams{}};
  const Eigen::Vector3d start(0, 0, 1), goal(22, 1.6, 1);
  const PlanResult r = planner.plan(request_to(goal, open, 1.0, 2.0));
  ASSERT_FALSE(is_stop(r.outcome)) << r.reason;
  EXPECT_FALSE(r.reaches_goal);
  const Eigen::Vector3d end = r.trajectory.at(r.trajectory.duration()).position;
  const Eigen::Vector3d direction = (goal - start).normalized();
  const Eigen::Vector3d off_line = (end - start) - (end - start).dot(direction) * direction;
  EXPECT_LT(off_line.norm(), 0.1);
  EXPECT_GT(end.x(), 10.0);
  // On the way, the drone never strays more than a cell from that line.
  for (double t = 0; t <= r.trajectory.duration(); t += 0.05) {
    const Eigen::Vector3d p = r.trajectory.at(t).position - start;
    EXPECT_LT((p - p.dot(direction) * direction).norm(), 0.1) << "t = " << t;
  }
}
