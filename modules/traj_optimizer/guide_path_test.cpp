#include "mpcde/traj_optimizer/guide_path.hpp"
#include "mpcde/traj_optimizer/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mpcde::traj_optimizer;
using test_support::Box;
using test_support::PillarField;

namespace {

const MapWindow kWindow = test_support::make_window({-1, -3, 0}, {9, 3, 2}, 0.1);
const Eigen::Vector3d kStart(0, 0, 1), kTarget(8, 0, 1);

// The least distance to an obstacle along the polyline, and whether it enters an unknown box.
double least_clearance(const GuidePath& path, const DistanceField& field, bool* enters_unknown) {
  double least = 1e9;
  *enters_unknown = false;
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    for (double s = 0; s <= 1; s += 0.002) {
      const Eigen::Vector3d p = path.points[i - 1] + s * (path.points[i] - path.points[i - 1]);
      least = std::min(least, field.distance(p, nullptr));
      *enters_unknown |= field.is_unknown(p);
    }
  }
  return least;
}

// A wall of pillars (0.3 m radius, 0.5 m apart) across the window at x = 4, with the pillars
// within 0.6 m of y = GAP_Y left out.
std::vector<test_support::Pillar> wall_with_gap(double gap_y) {
  std::vector<test_support::Pillar> wall;
  for (double y = -3; y <= 3.01; y += 0.5) {
    if (std::abs(y - gap_y) > 0.6) wall.push_back({Eigen::Vector2d(4, y), 0.3});
  }
  return wall;
}

}  // namespace

TEST(GuidePath, FindsAClearShortPathThroughAPillarWall) {
  // One gap of 1.4 m between surfaces, off the straight line.
  const PillarField field(kWindow, wall_with_gap(1.0));
  GuidePathSearch search(Clearances{});
  const auto path = search.search(field, kStart, kTarget);
  ASSERT_TRUE(path);
  EXPECT_TRUE(path->reached_target);
  EXPECT_EQ(path->points.front(), kStart);
  EXPECT_EQ(path->points.back(), kTarget);
  bool unknown = false;
  EXPECT_GE(least_clearance(*path, field, &unknown), 0.4 - 0.03);  // sampled at half a cell
  EXPECT_LE(path->points.size(), 5u);  // shortcut to a few vertices
}

// A target just inside a thin wall (0.3 m thick, a row of pillars from the window's east edge to
// x = 0.5) is nearer the wall's far face, but the drone is on the other side: the nearest open
// cell across the wall is reached only by a 12 m way round the wall's west end. The target moves
// to the drone's side instead (corridor seed 124 shuttled between the two for 35 s).
TEST(GuidePath, ABlockedTargetMovesToTheStartsSideOfAThinWall) {
  std::vector<test_support::Pillar> wall;
  for (double x = 0.5; x <= 9.01; x += 0.1) wall.push_back({Eigen::Vector2d(x, 0), 0.15});
  const PillarField field(kWindow, wall);
  GuidePathSearch search(Clearances{});
  const Eigen::Vector3d start(5, -1, 1), target(6, 0.1, 1);  // 0.45 m from the north face's open cells
  const auto path = search.search(field, start, target);
  ASSERT_TRUE(path);
  EXPECT_FALSE(path->reached_target);
  EXPECT_LT(path->points.back().y(), -0.15 - 0.4 + 0.05) << "the end lies on the start's side";
  EXPECT_LT((path->points.back() - target).norm(), 0.8 + 0.1);
  double length = 0;
  for (std::size_t i = 1; i < path->points.size(); ++i) length += (path->points[i] - path->points[i - 1]).norm();
  EXPECT_LT(length, 2.0);
}

TEST(GuidePath, AWayLongerThanTheBoundIsNotSought) {
  // The wall's only gap is 2.25 m off the straight line: the way through it is about 9.3 m.
  const PillarField field(kWindow, wall_with_gap(2.25));
  GuidePathSearch search(Clearances{});
  const auto free_length = search.search(field, kStart, kTarget);
  ASSERT_TRUE(free_length);
  ASSERT_TRUE(free_length->reached_target);
  double way = 0;
  for (std::size_t i = 1; i < free_length->points.size(); ++i) {
    way += (free_length->points[i] - free_length->points[i - 1]).norm();
  }
  EXPECT_GT(way, 9.0);

  // Bounded below that way, nothing: a bounded search reaches the target or fails.
  EXPECT_FALSE(search.search(field, kStart, kTarget, {}, 1.0, 8.6));
  // Bounded at the straight distance, an open straight way is still found.
  const PillarField open(kWindow, {});
  const auto straight = search.search(open, kStart, kTarget, {}, 1.0, (kTarget - kStart).norm());
  ASSERT_TRUE(straight);
  EXPECT_TRUE(straight->reached_target);
  EXPECT_EQ(straight->points.size(), 2u);
  // Bounded above it, the same way as without a bound.
  const auto roomy = search.search(field, kStart, kTarget, {}, 1.0, way + 0.5);
  ASSERT_TRUE(roomy);
  EXPECT_TRUE(roomy->reached_target);
  EXPECT_EQ(roomy->points, free_length->points);
}

TEST(GuidePath, PrefersObservedSpaceUnlessUnknownIsFree) {
  // Through the box costs 8 m + 2 m extra, around it about 8.4 m: the optimal search (no
  // heuristic inflation, which would bound the path only within a factor) goes round.
  const PillarField field(kWindow, {}, {Box{{3, -1, 0}, {5, 1, 2}}});
  GuidePathParams optimal;
  optimal.heuristic_weight = 1;
  GuidePathSearch careful(Clearances{}, optimal);
  const auto around = careful.search(field, kStart, kTarget);
  ASSERT_TRUE(around);
  bool unknown = true;
  least_clearance(*around, field, &unknown);
  EXPECT_FALSE(unknown);

  GuidePathParams blind;
  blind.unknown_cost = 0;
  const auto straight = GuidePathSearch(Clearances{}, blind).search(field, kStart, kTarget);
  ASSERT_TRUE(straight);
  EXPECT_EQ(straight->points.size(), 2u);
}

TEST(GuidePath, EndsNearestToAnEnclosedTargetAndMovesABlockedOne) {
  // A closed ring of overlapping pillars around the target.
  std::vector<test_support::Pillar> ring;
  for (int i = 0; i < 24; ++i) {
    const double a = 2 * M_PI * i / 24;
    ring.push_back({Eigen::Vector2d(6 + 1.2 * std::cos(a), 1.2 * std::sin(a)), 0.3});
  }
  const PillarField enclosed(kWindow, ring);
  GuidePathSearch search(Clearances{});
  const auto partial = search.search(enclosed, kStart, {6, 0, 1});
  ASSERT_TRUE(partial);
  EXPECT_FALSE(partial->reached_target);
  EXPECT_LT((partial->points.back() - Eigen::Vector3d(6, 0, 1)).head<2>().norm(), 1.2 + 0.3 + 0.4 + 0.2);

  const PillarField pillar(kWindow, {{Eigen::Vector2d(8, 0), 0.3}});
  const auto moved = search.search(pillar, kStart, kTarget);
  ASSERT_TRUE(moved);
  EXPECT_FALSE(moved->reached_target);
  EXPECT_GE(pillar.distance(moved->points.back(), nullptr), 0.4);
  EXPECT_LT((moved->points.back() - kTarget).norm(), 0.3 + 0.4 + 0.2);

  EXPECT_FALSE(search.search(pillar, {8, 0.1, 1}, kStart));  // starting inside the pillar
  EXPECT_FALSE(search.search(pillar, {20, 0, 1}, kStart));   // starting outside the window
}

TEST(GuidePath, PassesNeighboursWhereTheyWillBe) {
  const PillarField open(kWindow, {});
  GuidePathSearch search(Clearances{});
  auto least_distance = [](const GuidePath& path, const Eigen::Vector3d& p) {
    double least = 1e9;
    for (std::size_t i = 1; i < path.points.size(); ++i) {
      for (double s = 0; s <= 1; s += 0.01) {
        const Eigen::Vector3d q = path.points[i - 1] + s * (path.points[i] - path.points[i - 1]);
        least = std::min(least, ellipsoidal_distance(q, p, 4.0));
      }
    }
    return least;
  };
  // Hovering on the straight line: the path goes round it.
  const std::vector<PredictedNeighbour> hovering = {
      PredictedNeighbour::constant_velocity({4, 0, 1}, Eigen::Vector3d::Zero(), 0, 1.2, 0.7)};
  const auto around = search.search(open, kStart, kTarget, hovering, 1.0);
  ASSERT_TRUE(around);
  EXPECT_TRUE(around->reached_target);
  EXPECT_GE(least_distance(*around, {4, 0, 1}), 0.7);
  // Gone from the line before the drone gets there (at 1 m/s, 4 s later): straight on.
  const std::vector<PredictedNeighbour> passing = {
      PredictedNeighbour::constant_velocity({4, 0, 1}, {0, 2, 0}, 0, 10, 0.7)};
  const auto straight = search.search(open, kStart, kTarget, passing, 1.0);
  ASSERT_TRUE(straight);
  EXPECT_EQ(straight->points.size(), 2u);
}

TEST(GuidePath, TakesAWideGapOverOneBarelyWiderThanTwoClearances) {
  // A closed wall of pillars at x = 4 with two gaps: a narrow one whose middle row of cells
  // (y = 0.05) is 0.42 m from its pillars, and a wide one (y = 1.67 to 2.67) farther off the line.
  const std::vector<double> lower = {-0.67, -1.27, -1.87, -2.47, -3.07};
  auto wall = [&](const std::vector<double>& upper) {
    std::vector<test_support::Pillar> pillars;
    for (double y : lower) pillars.push_back({Eigen::Vector2d(4, y), 0.3});
    for (double y : upper) pillars.push_back({Eigen::Vector2d(4, y), 0.3});
    return PillarField(kWindow, pillars);
  };
  // Where the path crosses the wall's line x = 4.
  auto crossing_y = [](const GuidePath& path) {
    for (std::size_t i = 1; i < path.points.size(); ++i) {
      const Eigen::Vector3d &a = path.points[i - 1], &b = path.points[i];
      if (a.x() <= 4 && b.x() > 4) return a.y() + (b.y() - a.y()) * (4 - a.x()) / (b.x() - a.x());
    }
    return std::nan("");
  };
  const PillarField two_gaps = wall({0.77, 1.37, 2.97});
  GuidePathSearch search(Clearances{});
  const auto wide = search.search(two_gaps, kStart, kTarget);
  ASSERT_TRUE(wide);
  EXPECT_TRUE(wide->reached_target);
  EXPECT_NEAR(crossing_y(*wide), 2.17, 0.3);

  GuidePathParams no_margin;
  no_margin.gap_margin = 0;
  const auto straight = GuidePathSearch(Clearances{}, no_margin).search(two_gaps, kStart, kTarget);
  ASSERT_TRUE(straight);
  EXPECT_NEAR(crossing_y(*straight), 0.05, 0.06);

  // A target 0.42 m from a pillar (inside the margin, outside the clearance) is still reached
  // through the wide gap.
  std::vector<test_support::Pillar> with_target_pillar = {{Eigen::Vector2d(8, -0.72), 0.3}};
  for (double y : lower) with_target_pillar.push_back({Eigen::Vector2d(4, y), 0.3});
  for (double y : {0.77, 1.37, 2.97}) with_target_pillar.push_back({Eigen::Vector2d(4, y), 0.3});
  const PillarField near_target(kWindow, with_target_pillar);
  ASSERT_NEAR(near_target.distance(kTarget, nullptr), 0.42, 0.01);
  const auto to_near_target = search.search(near_target, kStart, kTarget);
  ASSERT_TRUE(to_near_target);
  EXPECT_TRUE(to_near_target->reached_target);
  EXPECT_EQ(to_near_target->points.back(), kTarget);
  EXPECT_NEAR(crossing_y(*to_near_target), 2.17, 0.3);

  // With the narrow gap the only way through, the search takes it.
  const auto through = search.search(wall({0.77, 1.37, 1.97, 2.57, 2.97}), kStart, kTarget);
  ASSERT_TRUE(through);
  EXPECT_TRUE(through->reached_target);
  EXPECT_NEAR(crossing_y(*through), 0.05, 0.06);
}

// A neighbour predicted to stay on the target (the tracker holds a prediction beyond its horizon)
// keeps it from being reached however the drone goes; one that leaves before the drone can get
// there, or comes only after, does not.
TEST(GuidePath, ATargetANeighbourHoldsIsNotReached) {
  const PillarField open(kWindow, {});
  GuidePathSearch search(Clearances{});
  const double clearance = 0.7, keep = clearance + Clearances{}.margin;
  const std::vector<PredictedNeighbour> holding = {
      PredictedNeighbour::constant_velocity(kTarget, Eigen::Vector3d::Zero(), 0, 1.2, clearance)};
  const auto short_of = search.search(open, kStart, kTarget, holding, 1.0);
  ASSERT_TRUE(short_of);
  EXPECT_FALSE(short_of->reached_target);
  const double end_distance = ellipsoidal_distance(short_of->points.back(), kTarget, 4.0);
  EXPECT_GE(end_distance, keep);
  EXPECT_LT(end_distance, keep + 0.2);
  EXPECT_FALSE(search.search(open, kStart, kTarget, holding, 1.0, 20.0));

  // Arriving at 1 m/s takes 8 s: a neighbour there now and gone at 2 m/s within 1 s, and one
  // that comes to the target from 6 m away at 0.5 m/s (12 s), leave it to the drone.
  const std::vector<PredictedNeighbour> leaving = {
      PredictedNeighbour::constant_velocity(kTarget, {0, 2, 0}, 0, 1.0, clearance)};
  const std::vector<PredictedNeighbour> coming = {
      PredictedNeighbour::constant_velocity(kTarget + Eigen::Vector3d(0, 6, 0), {0, -0.5, 0}, 0, 12,
                                            clearance)};
  for (const auto* neighbours : {&leaving, &coming}) {
    for (double bound : {std::numeric_limits<double>::infinity(), 20.0}) {
      const auto reached = search.search(open, kStart, kTarget, *neighbours, 1.0, bound);
      ASSERT_TRUE(reached);
      EXPECT_TRUE(reached->reached_target);
      EXPECT_EQ(reached->points.back(), kTarget);
    }
  }
}
