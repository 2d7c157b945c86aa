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

TEST(PassingRule, ShiftsTheKeepOutLeftOfTheRelativeMotionAndAgreesForBothDrones) {
  const Eigen::Vector3d a(0, 0, 1), b(6, 0.2, 1), va(1, 0, 0), vb(-1, 0, 0);
  const auto as_seen = [](const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    return PredictedNeighbour::constant_velocity(p, v, 0.0, 10, 0.7);
  };
  // A sees B head-on at a relative 2 m/s, over the 1 m/s at which the offset is full.
  const PredictedNeighbour b_for_a = passing_on_the_right(as_seen(b, vb), va, 0.3, 1.0);
  EXPECT_NEAR(b_for_a.clearance, 1.0, 1e-12);
  EXPECT_TRUE(b_for_a.position_at(0.0, nullptr).isApprox(b + Eigen::Vector3d(0, 0.3, 0)));
  Eigen::Vector3d velocity;
  EXPECT_TRUE(b_for_a.position_at(2.0, &velocity).isApprox(b + 2 * vb + Eigen::Vector3d(0, 0.3, 0)));
  EXPECT_TRUE(velocity.isApprox(vb));
  // B sees A shifted the other way: both keep out of the same relative ball.
  const PredictedNeighbour a_for_b = passing_on_the_right(as_seen(a, va), vb, 0.3, 1.0);
  EXPECT_TRUE((a - b_for_a.position_at(0.0, nullptr))
                  .isApprox(-(b - a_for_b.position_at(0.0, nullptr))));
  // The widened ball holds the true one: no point within 0.7 m of B is outside 1.0 m of its centre.
  EXPECT_LE((b - b_for_a.position_at(0.0, nullptr)).norm() + 0.7, b_for_a.clearance + 1e-12);
  // Half the relative speed, half the offset; none with no relative motion (drones abreast).
  const PredictedNeighbour slower = passing_on_the_right(as_seen(b, {0.5, 0, 0}), va, 0.3, 1.0);
  EXPECT_NEAR(slower.clearance, 0.85, 1e-12);
  EXPECT_TRUE(slower.position_at(0.0, nullptr).isApprox(b + Eigen::Vector3d(0, 0.15, 0)));
  const PredictedNeighbour abreast = passing_on_the_right(as_seen(b, va), va, 0.3, 1.0);
  EXPECT_EQ(abreast.clearance, 0.7);
  EXPECT_TRUE(abreast.position_at(1.0, nullptr).isApprox(b + va));
}

TEST(TrajectoryPlanner, PassesANeighbourComingHeadOnOnTheRight) {
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  // Head-on on the straight line, in flight at 1 m/s: the symmetric clearance leaves the side to
  // chance; the passing rule takes the drone's right (y < 0), as it takes the neighbour's.
  PlanRequest request = request_to({10, 0, 1}, open, 1.0, 2.0);
  request.start.velocity = Eigen::Vector3d(1, 0, 0);
  request.neighbours = {PredictedNeighbour::constant_velocity({8, 0, 1}, {-1, 0, 0}, 0.0, 100, 0.7)};
  const PlanResult passing = TrajectoryPlanner{PlannerParams{}}.plan(request);
  ASSERT_FALSE(is_stop(passing.outcome)) << passing.reason;
  // Where the two are nearest, the drone is to the right of the neighbour's line.
  double nearest = 1e9, side = 0;
  for (double s = 0; s <= passing.trajectory.duration(); s += 1e-2) {
    const Eigen::Vector3d p = passing.trajectory.at(s).position;
    const double d = (p - request.neighbours[0].position_at(s, nullptr)).norm();
    if (d < nearest) nearest = d, side = p.y();
  }
  EXPECT_LT(side, -0.3);
  EXPECT_GE(measure(passing.trajectory, open, request.neighbours).min_neighbour, 0.7);
}

TEST(TrajectoryPlanner, EasesAwayFromANeighbourFlownBesideAtLittleMoreThanTheClearance) {
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  // A neighbour abreast on the right, flying the same way at the same speed.
  const auto beside = [&](double gap, double comfort_distance) {
    PlanRequest request = request_to({10, 0, 1}, open, 1.0, 2.0);
    request.start.velocity = Eigen::Vector3d(1, 0, 0);
    request.neighbours = {PredictedNeighbour::constant_velocity({0, -gap, 1}, {1, 0, 0}, 0.0, 100, 0.7)};
    PlannerParams params;
    params.comfort_distance = comfort_distance;
    const PlanResult plan = TrajectoryPlanner{params}.plan(request);
    EXPECT_EQ(plan.outcome, PlanOutcome::kOptimised) << plan.reason;
    return plan;
  };
  const auto gap_at = [](const PlanResult& plan, double t) { return plan.trajectory.at(t).position.y() + 1.0; };
  // The paper's cost keeps C_s alone: the drone flies on at 1 m beside it.
  const PlanResult paper = beside(1.0, 0);
  EXPECT_NEAR(gap_at(paper, 4.0), 1.0, 0.05);
  // The comfort term takes it out to most of d_c within a few metres, at almost no cost in time.
  const PlanResult eased = beside(1.0, 1.5);
  EXPECT_GT(gap_at(eased, 4.0), 1.3);
  EXPECT_LT(eased.trajectory.duration(), 1.1 * paper.trajectory.duration());
  EXPECT_TRUE(eased.reaches_goal);
  // The comfort bearings must fade in, not out.
  PlannerParams reversed;
  reversed.comfort_bearings = {75, 45};
  EXPECT_THROW(TrajectoryPlanner{reversed}, std::invalid_argument);
  // Farther than d_c, nothing changes.
  const PlanResult far = beside(1.6, 1.5);
  const PlanResult far_paper = beside(1.6, 0);
  for (double t = 0; t <= far.trajectory.duration(); t += 0.1) {
    EXPECT_NEAR(far.trajectory.at(t).position.y(), far_paper.trajectory.at(t).position.y(), 1e-9) << t;
  }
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
  // A hair over the bound reads as over it: as many decimals as it takes.
  limits.max_velocity = 0.9996;
  const std::string hair = check_trajectory(line, 0, &map, {}, limits).violation;
  EXPECT_EQ(hair.rfind("speed 1.0000 m/s > 0.9996 m/s", 0), 0u) << hair;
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
  // line it heads along leaves the window, not level with the goal's side offset, which would
  // turn the drone across a neighbour abreast. Straight for the goal (keep_right_deg 0) the line
  // is the bearing to the goal; by default it is turned keep_right_deg to the right of it.
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  const Eigen::Vector3d start(0, 0, 1), goal(22, 1.6, 1);
  for (const double keep_right_deg : {0.0, 20.0}) {
    PlannerParams params;
    params.keep_right_deg = keep_right_deg;
    const PlanResult r = TrajectoryPlanner{params}.plan(request_to(goal, open, 1.0, 2.0));
    ASSERT_FALSE(is_stop(r.outcome)) << r.reason;
    EXPECT_FALSE(r.reaches_goal);
    const double bearing = std::atan2(goal.y() - start.y(), goal.x() - start.x()) -
                           keep_right_deg * M_PI / 180;
    const Eigen::Vector3d direction(std::cos(bearing), std::sin(bearing), 0);
    const Eigen::Vector3d end = r.trajectory.at(r.trajectory.duration()).position - start;
    EXPECT_LT((end - end.dot(direction) * direction).norm(), 0.1) << keep_right_deg;
    EXPECT_GT(end.x(), 10.0);
    // On the way, the drone never strays more than a cell from that line.
    for (double t = 0; t <= r.trajectory.duration(); t += 0.05) {
      const Eigen::Vector3d p = r.trajectory.at(t).position - start;
      EXPECT_LT((p - p.dot(direction) * direction).norm(), 0.1) << "t = " << t;
    }
  }
}

TEST(TrajectoryPlanner, HeadsAlongTheGoalsBearingWhereAWallBarsTheWayToTheRight) {
  // A wall of pillars 1.5 m to the right, along the whole window: the target 20 deg right of the
  // goal lies behind it, out of reach, so the plan heads for the goal's bearing instead.
  std::vector<Pillar> wall;
  for (double x = -1; x <= 11.5; x += 0.3) wall.push_back({Eigen::Vector2d(x, -1.5), 0.2});
  const PillarField walled(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), wall);
  const PlanResult r = TrajectoryPlanner{PlannerParams{}}.plan(request_to({22, 0, 1}, walled, 1.0, 2.0));
  ASSERT_FALSE(is_stop(r.outcome)) << r.reason;
  const Eigen::Vector3d end = r.trajectory.at(r.trajectory.duration()).position;
  EXPECT_GT(end.x(), 10.0);
  EXPECT_NEAR(end.y(), 0.0, 0.1);
  EXPECT_GE(measure(r.trajectory, walled).min_obstacle, kClearance);
}

TEST(TrajectoryPlanner, DropsKeepRightForAGoalOnceTheFlightStalls) {
  // Replans every 0.5 s towards a goal 22 m ahead, beyond the window: the plan's end lies right
  // of the bearing (y < 0) while the drone comes nearer, and on it (y = 0) once it has gone
  // keep_right_stall (10 s) without coming keep_right_progress (1 m) nearer, until the goal moves.
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  TrajectoryPlanner planner{PlannerParams{}};
  const auto end_y = [&](double t, const Eigen::Vector3d& goal, double x) {
    PlanRequest request = request_to(goal, open, 1.0, 2.0);
    request.start_utime = int64_t(t * 1e6);
    request.start.position.x() = x;
    const PlanResult r = planner.plan(request);
    EXPECT_FALSE(is_stop(r.outcome)) << r.reason;
    return r.trajectory.at(r.trajectory.duration()).position.y();
  };
  const Eigen::Vector3d goal(22, 0, 1);
  // 1.2 m of progress at 8 s restarts the 10 s: still turned at 17.5 s.
  for (double t = 0; t <= 17.5; t += 0.5) EXPECT_LT(end_y(t, goal, t < 8 ? 0 : 1.2), -1.0) << t;
  for (double t = 18.5; t <= 25; t += 0.5) EXPECT_NEAR(end_y(t, goal, 1.2), 0.0, 0.1) << t;
  // Coming nearer again does not bring keep right back for this goal; a new goal does.
  EXPECT_NEAR(end_y(25.5, goal, 3), 0.0, 0.1);
  EXPECT_LT(end_y(26, Eigen::Vector3d(22, 0.5, 1), 3), -1.0);
}

TEST(GeofencedField, IsTheNearerOfTheMapAndTheFencesFacesWithItsGradient) {
  const PillarField pillars(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1),
                            {Pillar{Eigen::Vector2d(5, 0), 0.3}});
  const GeofencedField fenced(pillars, {0, -2, 0}, {10, 2, 3});
  // Inside, near a face; outside, minus the distance to the box (to an edge, diagonally).
  EXPECT_NEAR(fenced.distance({2, 1.5, 1}, nullptr), 0.5, 1e-12);
  EXPECT_NEAR(fenced.distance({2, -2.5, 1}, nullptr), -0.5, 1e-12);
  EXPECT_NEAR(fenced.distance({-3, 6, 1}, nullptr), -5.0, 1e-12);
  // Near the pillar, the pillar's distance.
  EXPECT_NEAR(fenced.distance({5, 0.8, 1}, nullptr), pillars.distance({5, 0.8, 1}, nullptr), 1e-12);
  // The gradient against central differences, inside and outside, away from the kinks.
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(2, 1.5, 1), Eigen::Vector3d(2, -2.5, 1),
                                  Eigen::Vector3d(-3, 6, 1), Eigen::Vector3d(5, 0.8, 1),
                                  Eigen::Vector3d(9.7, 0.2, 1.5)}) {
    Eigen::Vector3d gradient, numeric;
    fenced.distance(p, &gradient);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d h = 1e-6 * Eigen::Vector3d::Unit(k);
      numeric[k] = (fenced.distance(p + h, nullptr) - fenced.distance(p - h, nullptr)) / 2e-6;
    }
    EXPECT_TRUE(gradient.isApprox(numeric, 1e-5)) << p.transpose() << ": " << gradient.transpose();
  }
}

TEST(TrajectoryPlanner, KeepsTheObstacleClearanceFromTheGeofence) {
  // A geofence 1.2 m to the right of the drone's line, the goal 22 m ahead: keep right would
  // take the plan across the fence, so it heads along the bearing, inside the fence by the
  // obstacle clearance all the way.
  const PillarField open(test_support::make_window({-1, -5, 0}, {11, 5, 3}, 0.1), {});
  const GeofencedField fenced(open, {-5, -1.2, 0}, {30, 5, 3});
  const PlanResult r = TrajectoryPlanner{PlannerParams{}}.plan(request_to({22, 0, 1}, fenced, 1.0, 2.0));
  ASSERT_FALSE(is_stop(r.outcome)) << r.reason;
  EXPECT_GT(r.trajectory.at(r.trajectory.duration()).position.x(), 10.0);
  EXPECT_GE(measure(r.trajectory, fenced).min_obstacle, kClearance);
  double least_y = 0;
  for (double t = 0; t <= r.trajectory.duration(); t += 0.01) {
    least_y = std::min(least_y, r.trajectory.at(t).position.y());
  }
  EXPECT_GE(least_y, -1.2 + kClearance);
}
