// The planner on random forests from the simulator's forest generator (the world's presets).
#include "mpcde/traj_optimizer/test_support.hpp"
#include "mpcde/traj_optimizer/trajectory_planner.hpp"

#include "mpcde/sim/forest.hpp"

#include <gtest/gtest.h>

using namespace mpcde::traj_optimizer;
using namespace test_support;

namespace {

// A random forest between a start at x = 0 and a goal at x = 10, both kept clear.
PillarField forest(uint64_t seed, const char* preset) {
  mpcde::sim::ForestSpec spec = mpcde::sim::forest_preset(preset);
  spec.count = 0;
  spec.region_min = Eigen::Vector2d(1, -4);
  spec.region_max = Eigen::Vector2d(9, 4);
  spec.keep_out = {{Eigen::Vector2d(0, 0), 1.0}, {Eigen::Vector2d(10, 0), 1.0}};
  std::vector<test_support::Pillar> pillars;
  for (const mpcde::sim::Prism& p : mpcde::sim::generate_forest(spec, seed)) {
    pillars.push_back({p.center, p.radius});
  }
  return PillarField(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), pillars);
}

}  // namespace

TEST(TrajectoryPlanner, RespectsLimitsAndClearanceOnRandomForests) {
  PlannerParams params;
  params.check_horizon = 0;  // the whole plan, to compare with the independent look at all of it
  TrajectoryPlanner planner{params};
  const Eigen::Vector3d goal(10, 0, 1);
  for (uint64_t seed = 1; seed <= 10; ++seed) {
    const PillarField map = forest(seed, seed % 2 ? "dense" : "medium");
    const double v_max = seed % 3 == 0 ? 2.0 : 1.0, a_max = 2.0;
    const PlanResult result = planner.plan(request_to(goal, map, v_max, a_max));
    ASSERT_FALSE(is_stop(result.outcome)) << "seed " << seed << ": " << result.reason;
    EXPECT_TRUE(result.reaches_goal);
    const Measured m = measure(result.trajectory, map);
    EXPECT_LE(m.max_speed, 1.05 * v_max) << "seed " << seed;
    EXPECT_LE(m.max_accel, 1.05 * a_max) << "seed " << seed;
    EXPECT_GE(m.min_obstacle, kClearance) << "seed " << seed;
    // The planner's own dense check saw the same.
    EXPECT_NEAR(result.check.max_speed, m.max_speed, 0.01);
    EXPECT_NEAR(result.check.max_acceleration, m.max_accel, 0.05);
    EXPECT_NEAR(result.check.min_obstacle_distance, m.min_obstacle, 0.01);
    const auto end = result.trajectory.at(result.trajectory.duration());
    EXPECT_LT((end.position - goal).norm(), 1e-6);
    EXPECT_LT(end.velocity.norm(), 1e-6);
    EXPECT_LT(end.acceleration.norm(), 1e-6);
  }
}

TEST(TrajectoryPlanner, BrakesWithAReasonWhenThereIsNoSafePlan) {
  const PillarField map = forest(3, "dense");
  TrajectoryPlanner planner{PlannerParams{}};
  auto expect_braking = [](const PlanResult& r, const std::string& reason_part,
                           const BoundaryState& start) {
    EXPECT_EQ(r.outcome, PlanOutcome::kBraking);
    EXPECT_NE(r.reason.find(reason_part), std::string::npos) << r.reason;
    EXPECT_FALSE(r.reaches_goal);
    const auto first = r.trajectory.at(0), last = r.trajectory.at(r.trajectory.duration());
    EXPECT_LT((first.position - start.position).norm(), 1e-9);
    EXPECT_LT((first.velocity - start.velocity).norm(), 1e-9);
    EXPECT_LT(last.velocity.norm(), 1e-9);
    EXPECT_LT(last.acceleration.norm(), 1e-9);
  };
  const PlanRequest nan_goal = request_to({std::nan(""), 0, 1}, map, 1, 2);
  expect_braking(planner.plan(nan_goal), "non-finite goal", nan_goal.start);
  PlanRequest no_map = request_to({10, 0, 1}, map, 1, 2);
  no_map.map = nullptr;
  no_map.start.velocity = Eigen::Vector3d(1, 0, 0);
  const PlanResult blind = planner.plan(no_map);
  expect_braking(blind, "no local map", no_map.start);
  // Stopping from 1 m/s within a_max = 2 m/s^2.
  for (double t = 0; t <= blind.trajectory.duration(); t += 0.01) {
    EXPECT_LE(blind.trajectory.at(t).acceleration.norm(), 2.0 * (1 + 1e-6));
  }
  EXPECT_THROW(planner.plan(request_to({10, 0, 1}, map, 0, 2)), std::invalid_argument);
}

TEST(TrajectoryPlanner, HeadsForTheWindowEdgeWhenTheGoalLiesBeyondIt) {
  const PillarField map = forest(4, "medium");
  TrajectoryPlanner planner{PlannerParams{}};
  const PlanResult r = planner.plan(request_to({30, 2, 1}, map, 1.5, 2.0));
  ASSERT_FALSE(is_stop(r.outcome)) << r.reason;
  EXPECT_FALSE(r.reaches_goal);
  const auto end = r.trajectory.at(r.trajectory.duration());
  EXPECT_TRUE(map.window().contains(end.position));
  EXPECT_GT(end.position.x(), 10.0);  // at the far edge (11 m) less the margin
  EXPECT_LT(end.velocity.norm(), 1e-6);
}

TEST(TrajectoryPlanner, PassesAHeadOnNeighbourOnOneSide) {
  const PillarField map = forest(5, "medium");
  TrajectoryPlanner planner{PlannerParams{}};
  PlanRequest request = request_to({10, 0, 1}, map, 1.0, 2.0);
  // Flying the same line the other way at 1 m/s, as the tracker predicts it (1.2 s, then held).
  request.neighbours = {PredictedNeighbour::constant_velocity({7, 0, 1}, {-1, 0, 0}, 0.0, 1.2, 0.7)};
  const PlanResult result = planner.plan(request);
  ASSERT_FALSE(is_stop(result.outcome)) << result.reason;
  const Measured m = measure(result.trajectory, map, request.neighbours);
  EXPECT_GE(m.min_neighbour, 0.7);
  EXPECT_GE(m.min_obstacle, kClearance);
  EXPECT_LE(m.max_speed, 1.05);
  EXPECT_LE(m.max_accel, 1.05 * 2.0);
}
