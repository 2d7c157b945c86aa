#include "mpcde/yaw_planner/coverage.hpp"

#include "mpcde/yaw_planner/test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mpcde::yaw_planner;
using namespace mpcde::yaw_planner::test_support;

namespace {

const Eigen::Vector3d kObserver(0.05, 0.05, 1.05);
constexpr double kFov = 85 * M_PI / 180;

LocalMap unknown_map() {
  return map_of(grid({-5, -5, 0}, {100, 100, 20}),
                [](const Eigen::Vector3d&) { return CellState::kUnknown; });
}

}  // namespace

TEST(ViewFan, SectorsAndSweepsWrapRound) {
  const ViewFan fan({0, 1, 2, 3, 4, 5, 6, 7, 8, 9}, 4);
  EXPECT_EQ(fan.sector(0), 8 + 9 + 0 + 1);  // bins -2..1
  EXPECT_EQ(fan.swept(0, 0), fan.sector(0));
  EXPECT_EQ(fan.swept(0, 1), 8 + 9 + 0 + 1 + 2);  // turning up adds the upper end
  EXPECT_EQ(fan.swept(0, 9), 7 + 8 + 9 + 0 + 1);  // turning down, across 0, the lower end
  EXPECT_EQ(fan.swept(9, 0), fan.swept(0, 9));
  EXPECT_EQ(fan.swept(0, 7), 5 + 6 + 7 + 8 + 9 + 0 + 1);  // the short way: down by 3
  EXPECT_EQ(fan.swept(0, 5), 45 - 7);                     // all but one bin
}

TEST(Coverage, SeventyTwoRaysPerFieldOfView) {
  const CoverageEstimator e(kFov, CoverageParams{});
  EXPECT_EQ(e.sector_bins(), 72);
  EXPECT_EQ(e.bins(), 305);
  EXPECT_EQ(e.bin_of(M_PI), e.bin_of(-M_PI));
  EXPECT_EQ(e.bin_of(0), 0);
  EXPECT_EQ(e.bin_of(-1e-9), e.bins() - 1);
}

TEST(Coverage, UnknownSpaceAllRoundGivesFullSectorsEveryWay) {
  const LocalMap map = unknown_map();
  CoverageEstimator e(kFov, CoverageParams{});
  const CoverageSnapshot snapshot = e.snapshot(map);
  const ViewFan fan = snapshot.fan(kObserver);
  // The sector's area: 0.5 r^2 fov = 15.0 m^2, 1502 cells of 0.1 m.
  const double full = 0.5 * 4.5 * 4.5 * kFov / 0.01;
  for (double yaw = -3; yaw < 3.2; yaw += 0.5) {
    EXPECT_NEAR(fan.sector(e.bin_of(yaw)), full, 0.05 * full) << yaw;
  }
  EXPECT_NEAR(snapshot.cells_per_bin() * e.sector_bins(), full, 0.02 * full);
}

TEST(Coverage, ObstaclesShadowWhatLiesBehindThem) {
  // A wall 1 m ahead along +x, 4 m wide, everything unknown.
  const LocalMap map = map_of(grid({-5, -5, 0}, {100, 100, 20}), [](const Eigen::Vector3d& c) {
    return c.x() > 1 && c.x() < 1.1 && std::abs(c.y()) < 2 ? CellState::kOccupied
                                                           : CellState::kUnknown;
  });
  CoverageEstimator e(kFov, CoverageParams{});
  const ViewFan fan = e.snapshot(map).fan(kObserver);
  // Facing the wall only the triangle before it is seen: 1 m * tan(42.5 deg) = 0.92 m^2.
  EXPECT_NEAR(fan.sector(e.bin_of(0)), 92, 25);
  EXPECT_GT(fan.sector(e.bin_of(M_PI)), 1400);
}

TEST(Coverage, KnownCellsAndTheRecentWindowAreNotNew) {
  const LocalMap map = map_of(grid({-5, -5, 0}, {100, 100, 20}), [](const Eigen::Vector3d& c) {
    return c.y() < 0 ? CellState::kFree : CellState::kUnknown;  // the right half seen
  });
  CoverageParams params;
  params.window_s = 1.0;
  CoverageEstimator e(kFov, params);
  {
    const ViewFan fan = e.snapshot(map).fan(kObserver);
    EXPECT_LT(fan.sector(e.bin_of(-M_PI / 2)), 10);
    EXPECT_GT(fan.sector(e.bin_of(M_PI / 2)), 1400);
  }
  // The camera just looked left: that sector is covered although the map does not know it yet,
  // and a sweep further left adds the slice entering the view.
  e.record_view(1000000, kObserver, M_PI / 2);
  {
    const CoverageSnapshot snapshot = e.snapshot(map);
    const ViewFan fan = snapshot.fan(kObserver);
    EXPECT_LT(fan.sector(e.bin_of(M_PI / 2)), 10);
    const int left = e.bin_of(M_PI / 2), further = e.bin_of(M_PI / 2 + 0.2);
    EXPECT_NEAR(fan.swept(left, further) - fan.sector(left),
                (further - left) * snapshot.cells_per_bin(),
                0.15 * (further - left) * snapshot.cells_per_bin());
  }
  // Once the view is older than the window it no longer counts.
  e.record_view(2500000, Eigen::Vector3d(100, 100, 1), 0);
  EXPECT_GT(e.snapshot(map).fan(kObserver).sector(e.bin_of(M_PI / 2)), 1400);
}
