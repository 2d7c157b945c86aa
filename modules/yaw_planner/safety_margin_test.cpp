#include "mpcde/yaw_planner/safety_margin.hpp"

#include "mpcde/yaw_planner/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mpcde::yaw_planner;
using namespace mpcde::yaw_planner::test_support;

namespace {

constexpr int64_t kNow = 1000000;
constexpr double kSpeedLimit = 1.0;  // m/s, the mission's

// 10 x 10 x 2 m from (-5, -5, 0), a floor of occupied cells (z < 0.1), free where |y| < HALF_WIDTH
// and x < 3, unknown elsewhere: a corridor that has been seen up to x = 3.
LocalMap corridor(double half_width) {
  return map_of(grid({-5, -5, 0}, {100, 100, 20}), [half_width](const Eigen::Vector3d& c) {
    if (c.z() < 0.1) return CellState::kOccupied;
    return std::abs(c.y()) < half_width && c.x() < 3 ? CellState::kFree : CellState::kUnknown;
  });
}

// Along the corridor at SPEED from a cell centre at the flight height.
mpcde::trajectory::PolynomialTrajectory along_x(double speed, double duration_s = 10) {
  return straight({0.05, 0.05, 1.05}, {speed, 0, 0}, duration_s, kNow);
}

}  // namespace

TEST(SafetyMargin, SafePointIsTheLastPointThroughConfirmedFreeSpace) {
  const LocalMap map = corridor(1.0);
  const SafetyProfile s = evaluate_safety(map, along_x(1.0), kNow, kSpeedLimit, SafetyParams{});
  // Cells whose centre is within the inflation radius (0.15 m) of the unknown beyond x = 3 do not
  // let the vehicle through: the last free one is [2.8, 2.9), entered after 2.75 s.
  EXPECT_NEAR(s.safe_time_s, 2.8, 0.05 + 1e-9);
  EXPECT_NEAR(s.safe_point.x(), 0.05 + s.safe_time_s, 1e-9);
  EXPECT_LE(s.safe_point.x(), 2.9 + 1e-9);
}

TEST(SafetyMargin, MarginIsTheSmallerOfFreeDistanceOverSpeedAndTimeLeft) {
  const LocalMap map = corridor(1.0);
  SafetyParams params;
  const SafetyProfile s = evaluate_safety(map, along_x(1.0), kNow, kSpeedLimit, params);
  ASSERT_EQ(s.margins.size(), std::size_t(std::lround(s.safe_time_s / params.sample_step_s)) + 1);
  // On the axis the nearest unknown cell centre is 1.0 m away sideways (y = 1.05); minus the
  // inflation 0.85 m, at 1 m/s 0.85 s.
  EXPECT_NEAR(s.margin_now_s(), 0.85, 1e-6);
  EXPECT_NEAR(s.margins[20], 0.85, 1e-6);  // tau = 1 s, x = 1.05: still the sides
  // tau = 2.5 s, x = 2.55: 0.35 m to the unknown ahead, and only 0.3 s before the safe point.
  const double tau_s = s.safe_time_s;
  EXPECT_NEAR(s.margins[50], std::min(0.35, tau_s - 2.5), 1e-6);
  EXPECT_NEAR(s.margins.back(), 0, 1e-6);  // at the safe point no time is left
  EXPECT_NEAR(s.speed_mps, 1.0, 1e-12);
  // tau + S(tau) is smallest now: nothing narrows faster than the drone advances.
  EXPECT_NEAR(s.decision_margin_s, 0.85, 1e-6);
}

TEST(SafetyMargin, FasterThanVmaxUsesTheTrajectorysSpeed) {
  const LocalMap map = corridor(1.0);
  const SafetyProfile s = evaluate_safety(map, along_x(2.0), kNow, kSpeedLimit, SafetyParams{});
  EXPECT_NEAR(s.speed_mps, 2.0, 1e-9);
  EXPECT_NEAR(s.margin_now_s(), 0.85 / 2, 1e-6);
  EXPECT_NEAR(s.safe_time_s, 1.4, 0.05 + 1e-9);
}

TEST(SafetyMargin, ASlowerMissionJudgesTheSameDistanceAtItsOwnSpeedLimit) {
  const LocalMap map = corridor(1.0);
  const SafetyProfile s = evaluate_safety(map, along_x(0.5), kNow, 0.5, SafetyParams{});
  EXPECT_NEAR(s.speed_mps, 0.5, 1e-12);
  EXPECT_NEAR(s.margin_now_s(), 0.85 / 0.5, 1e-6);
  // The same flight judged at a faster limit has half the margin.
  const SafetyProfile fast = evaluate_safety(map, along_x(0.5), kNow, 1.0, SafetyParams{});
  EXPECT_NEAR(fast.margin_now_s(), 0.85, 1e-6);
}

TEST(SafetyMargin, WideCorridorIsLimitedByTheSafeTime) {
  const LocalMap map = corridor(3.0);
  const SafetyProfile s = evaluate_safety(map, along_x(1.0), kNow, kSpeedLimit, SafetyParams{});
  // Sideways 3.0 m - 0.15 = 2.85 m; the safe point 2.8 s ahead binds.
  EXPECT_NEAR(s.margin_now_s(), s.safe_time_s, 1e-6);
  EXPECT_NEAR(s.decision_margin_s, s.safe_time_s, 1e-6);  // distance fields are floats
  EXPECT_GT(s.decision_margin_s, 1.2 * M_PI / 2 + 0.1);   // the camera may look away
}

TEST(SafetyMargin, VolumetricFreeDistanceCountsTheFloor) {
  const LocalMap map = corridor(3.0);
  SafetyParams params;
  params.clearance = Clearance::kVolumetric;
  const SafetyProfile s = evaluate_safety(map, along_x(1.0), kNow, kSpeedLimit, params);
  // The floor's cells are centred at z = 0.05, 1.0 m below: 0.85 s, under tau_t for good.
  EXPECT_NEAR(s.margin_now_s(), 0.85, 1e-6);
  const FreeDistance horizontal(map, Clearance::kHorizontal);
  EXPECT_NEAR(horizontal.at({0.05, 0.05, 1.05}), 2.85, 1e-6);
  EXPECT_EQ(horizontal.at({0.05, 0.05, 2.5}), 0);  // above the grid: unknown
}

TEST(SafetyMargin, ObstacleOnThePathEndsTheConfirmedStretch) {
  const LocalMap map = map_of(grid({-5, -5, 0}, {100, 100, 20}), [](const Eigen::Vector3d& c) {
    return (c.head<2>() - Eigen::Vector2d(1.5, 0)).norm() < 0.3 ? CellState::kOccupied
                                                                : CellState::kFree;
  });
  const SafetyProfile s = evaluate_safety(map, along_x(1.0), kNow, kSpeedLimit, SafetyParams{});
  // The pillar's cells start at x = 1.2; the vehicle fits in the cells centred up to 1.05.
  EXPECT_LE(s.safe_point.x(), 1.1 + 1e-9);
  EXPECT_GE(s.safe_point.x(), 1.0);
  EXPECT_LE(s.margins.back(), 1e-9);
}

TEST(SafetyMargin, HoverInFreeSpaceIsSafeUpToTheSearchLimitAndMotionOnlyToTheEnd) {
  const LocalMap map = corridor(3.0);
  SafetyParams params;
  params.max_safe_time_s = 4.0;
  const SafetyProfile hover =
      evaluate_safety(map, straight({0.05, 0.05, 1.05}, Eigen::Vector3d::Zero(), 1.0, kNow), kNow,
                      kSpeedLimit, params);
  EXPECT_NEAR(hover.safe_time_s, 4.0, 1e-9);
  // A trajectory ending in motion after 1 s: where it goes after its end is not known.
  const SafetyProfile moving = evaluate_safety(map, along_x(1.0, 1.0), kNow, kSpeedLimit, params);
  EXPECT_NEAR(moving.safe_time_s, 1.0, 1e-9);
}

TEST(SafetyMargin, StartingOutsideConfirmedSpaceHasNoMargin) {
  const LocalMap unknown = map_of(grid({-5, -5, 0}, {100, 100, 20}),
                                  [](const Eigen::Vector3d&) { return CellState::kUnknown; });
  const SafetyProfile s = evaluate_safety(unknown, along_x(1.0), kNow, kSpeedLimit, SafetyParams{});
  EXPECT_EQ(s.safe_time_s, 0);
  EXPECT_LE(s.margin_now_s(), 0);
  EXPECT_LE(s.decision_margin_s, 0);
}

TEST(SafetyMargin, EsdfClearanceIgnoresUnknownSpaceButNotObstacles) {
  // The corridor's sides are unknown: paper reading R8's d_free stops there, the paper's ESDF does not.
  LocalMap map = map_of(grid({-5, -5, 0}, {100, 100, 20}), [](const Eigen::Vector3d& c) {
    if (c.z() < 0.1) return CellState::kOccupied;
    if (std::abs(c.x() - 0.05) < 0.01 && std::abs(c.y() - 2.05) < 0.01) return CellState::kOccupied;
    return std::abs(c.y()) < 1.0 && c.x() < 3 ? CellState::kFree : CellState::kUnknown;
  });
  const FreeDistance horizontal(map, Clearance::kHorizontal);
  const FreeDistance esdf(map, Clearance::kHorizontalObstacles);
  EXPECT_NEAR(horizontal.at({0.05, 0.05, 1.05}), 0.85, 1e-6);
  // The one occupied cell of the layer, in the unknown 2.0 m to the side; minus the inflation.
  EXPECT_NEAR(esdf.at({0.05, 0.05, 1.05}), 1.85, 1e-6);
  // The unknown ahead still ends the confirmed stretch: tau_s bounds the margin.
  SafetyParams params;
  params.clearance = Clearance::kHorizontalObstacles;
  const SafetyProfile s = evaluate_safety(map, along_x(1.0), kNow, kSpeedLimit, params);
  EXPECT_NEAR(s.safe_time_s, 2.8, 0.05 + 1e-9);
  EXPECT_NEAR(s.margin_now_s(), 1.85, 1e-6);
  EXPECT_NEAR(s.margins.back(), 0, 1e-6);
}
