#include "mpcde/local_map/local_map.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

using namespace mpcde;
using namespace mpcde::local_map;

namespace {

GridGeometry geometry(Eigen::Vector3i size, double resolution = 0.1,
                      Eigen::Vector3d origin = Eigen::Vector3d(-1.0, 2.0, 0.5)) {
  GridGeometry g;
  g.origin = origin;
  g.resolution = resolution;
  g.size = size;
  return g;
}

// A grid of FILL with the listed cells set to STATE.
std::vector<CellState> cells_with(const GridGeometry& g, CellState fill,
                                  const std::vector<Eigen::Vector3i>& listed, CellState state) {
  std::vector<CellState> cells(g.cell_count(), fill);
  for (const auto& c : listed) cells[g.index(c)] = state;
  return cells;
}

// A random grid: each cell occupied with probability OCCUPIED, else free up to FREE_BELOW, else
// unknown.
std::vector<CellState> random_cells(const GridGeometry& g, double occupied, double free_below,
                                    std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<CellState> cells(g.cell_count());
  for (auto& c : cells) {
    const double x = u(rng);
    c = x < occupied ? CellState::kOccupied : x < free_below ? CellState::kFree : CellState::kUnknown;
  }
  return cells;
}

}  // namespace

TEST(LocalMap, MessageRoundTripKeepsEveryCell) {
  const GridGeometry g = geometry({17, 9, 5});
  std::mt19937 rng(3);
  std::vector<CellState> cells(g.cell_count());
  for (auto& c : cells) c = CellState(rng() % 3);
  const LocalMap map(g, cells, 0.0);
  const local_map_t msg = map.to_message(1234);
  EXPECT_EQ(msg.utime, 1234);
  int runs = 1;
  for (std::size_t c = 1; c < cells.size(); ++c) runs += cells[c] != cells[c - 1];
  EXPECT_EQ(msg.num_runs, runs);

  const LocalMap rebuilt = LocalMap::from_message(msg, 0.0);
  EXPECT_EQ(rebuilt.cells(), cells);
  EXPECT_EQ(rebuilt.geometry().size, g.size);
  EXPECT_EQ(rebuilt.geometry().origin, g.origin);
  const Eigen::Vector3d p = g.origin + Eigen::Vector3d(0.83, 0.41, 0.22);
  EXPECT_EQ(rebuilt.obstacle_distance(p).distance, map.obstacle_distance(p).distance);
  EXPECT_EQ(rebuilt.free_distance(p).gradient, map.free_distance(p).gradient);
}

TEST(LocalMap, RejectsMalformedMessages) {
  const GridGeometry g = geometry({4, 3, 2});
  const local_map_t good =
      encode_local_map(g, cells_with(g, CellState::kFree, {{1, 1, 1}}, CellState::kOccupied), 0);
  EXPECT_NO_THROW(LocalMap::from_message(good, 0.1));

  auto rejected = [&](auto&& spoil) {
    local_map_t msg = good;
    spoil(msg);
    EXPECT_THROW(LocalMap::from_message(msg, 0.1), std::invalid_argument);
  };
  rejected([](local_map_t& m) { m.run_length[0] += 1; });   // covers too many cells
  rejected([](local_map_t& m) { m.run_length[0] -= 1; });   // too few
  rejected([](local_map_t& m) { m.run_length[1] = 0; });    // empty run
  rejected([](local_map_t& m) { m.run_length[1] = -5; });
  rejected([](local_map_t& m) { m.run_state[0] = 7; });     // no such state
  rejected([](local_map_t& m) { m.num_runs += 1; });        // arrays shorter than claimed
  rejected([](local_map_t& m) { m.resolution_m = 0; });
  rejected([](local_map_t& m) { m.resolution_m = std::nan(""); });
  rejected([](local_map_t& m) { m.origin[1] = INFINITY; });
  rejected([](local_map_t& m) { m.size[2] = 0; });
  rejected([](local_map_t& m) { m.size[0] = 1 << 20; });
  EXPECT_THROW(LocalMap(g, std::vector<CellState>(5), 0.0), std::invalid_argument);
  EXPECT_THROW(LocalMap(g, std::vector<CellState>(g.cell_count()), -0.1), std::invalid_argument);
}

TEST(LocalMap, ObstacleDistanceIsEuclideanBetweenCellCentres) {
  const GridGeometry g = geometry({21, 21, 11});
  const Eigen::Vector3i obstacle(10, 10, 5);
  const LocalMap map(g, cells_with(g, CellState::kFree, {obstacle}, CellState::kOccupied), 0.0);
  for (const Eigen::Vector3i& c : {Eigen::Vector3i(10, 10, 5), Eigen::Vector3i(13, 10, 5),
                                  Eigen::Vector3i(0, 0, 0), Eigen::Vector3i(20, 3, 10)}) {
    EXPECT_NEAR(map.obstacle_distance(g.centre_of(c)).distance,
                (c - obstacle).cast<double>().norm() * g.resolution, 1e-6)
        << c.transpose();
  }
  // Between centres the gradient is that of the interpolant: compare with finite differences.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(0.1, 0.9);
  const Eigen::Vector3d extent = g.size.cast<double>() * g.resolution;
  for (int n = 0; n < 50; ++n) {
    const Eigen::Vector3d p = g.origin + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(extent);
    const DistanceSample s = map.obstacle_distance(p);
    for (int axis = 0; axis < 3; ++axis) {
      const Eigen::Vector3d h = Eigen::Vector3d::Unit(axis) * 1e-5;
      const double numeric =
          (map.obstacle_distance(p + h).distance - map.obstacle_distance(p - h).distance) / 2e-5;
      EXPECT_NEAR(s.gradient[axis], numeric, 1e-3) << p.transpose();
    }
  }
  // Away from the obstacle the gradient points away from it.
  const Eigen::Vector3d p = g.centre_of(obstacle) + Eigen::Vector3d(0.43, 0.21, -0.12);
  EXPECT_GT(map.obstacle_distance(p).gradient.dot(p - g.centre_of(obstacle)), 0);
}

TEST(LocalMap, InsideOccupiedBlocksDistancesAreNegative) {
  const GridGeometry g = geometry({15, 15, 15});
  std::vector<Eigen::Vector3i> block;
  for (int k = 5; k < 10; ++k)
    for (int j = 5; j < 10; ++j)
      for (int i = 5; i < 10; ++i) block.emplace_back(i, j, k);
  const LocalMap map(g, cells_with(g, CellState::kFree, block, CellState::kOccupied), 0.0);
  EXPECT_NEAR(map.obstacle_distance(g.centre_of({5, 7, 7})).distance, 0.0, 1e-6);   // shell
  EXPECT_NEAR(map.obstacle_distance(g.centre_of({7, 7, 7})).distance, -0.2, 1e-6);  // 3 cells in
  EXPECT_NEAR(map.obstacle_distance(g.centre_of({4, 7, 7})).distance, 0.1, 1e-6);
}

TEST(LocalMap, InflationIsSubtractedFromBothDistances) {
  const GridGeometry g = geometry({11, 11, 11});
  const auto cells = cells_with(g, CellState::kFree, {{5, 5, 5}}, CellState::kOccupied);
  const LocalMap bare(g, cells, 0.0), inflated(g, cells, 0.15);
  const Eigen::Vector3d p = g.centre_of({8, 5, 5}) + Eigen::Vector3d(0.01, 0.02, 0.03);
  EXPECT_NEAR(inflated.obstacle_distance(p).distance, bare.obstacle_distance(p).distance - 0.15,
              1e-12);
  EXPECT_NEAR(inflated.free_distance(p).distance, bare.free_distance(p).distance - 0.15, 1e-12);
  EXPECT_EQ(inflated.free_distance(p).gradient, bare.free_distance(p).gradient);
}

TEST(LocalMap, FreeDistanceCountsUnknownCellsAndTheOutside) {
  const GridGeometry g = geometry({21, 21, 21});
  const Eigen::Vector3i centre(10, 10, 10);
  const LocalMap all_free(g, std::vector<CellState>(g.cell_count(), CellState::kFree), 0.0);
  // Nearest unknown: the layer just outside the grid, 11 cells away.
  EXPECT_NEAR(all_free.free_distance(g.centre_of(centre)).distance, 1.1, 1e-6);
  EXPECT_NEAR(all_free.obstacle_distance(g.centre_of(centre)).distance,
              g.size.cast<double>().norm() * g.resolution, 1e-5);  // nothing occupied
  // It keeps falling beyond the cell centres, so points outside the grid are never free.
  const Eigen::Vector3d outside = g.centre_of({20, 10, 10}) + Eigen::Vector3d(0.3, 0, 0);
  EXPECT_NEAR(all_free.free_distance(outside).distance, 0.1 - 0.3, 1e-6);
  EXPECT_NEAR(all_free.free_distance(outside).gradient.x(), -1.0, 1e-9);
  EXPECT_EQ(all_free.state_at(outside), CellState::kUnknown);

  const LocalMap with_unknown(
      g, cells_with(g, CellState::kFree, {{10, 13, 10}}, CellState::kUnknown), 0.0);
  EXPECT_NEAR(with_unknown.free_distance(g.centre_of(centre)).distance, 0.3, 1e-6);
  EXPECT_NEAR(with_unknown.free_distance(g.centre_of({10, 13, 10})).distance, 0.0, 1e-6);
  EXPECT_NEAR(with_unknown.obstacle_distance(g.centre_of(centre)).distance,
              all_free.obstacle_distance(g.centre_of(centre)).distance, 1e-6);

  // Deep in unknown space: minus the distance to the nearest free cell (plus one cell).
  const LocalMap mostly_unknown(g, cells_with(g, CellState::kUnknown, {centre}, CellState::kFree), 0.0);
  EXPECT_NEAR(mostly_unknown.free_distance(g.centre_of({10, 10, 15})).distance, 0.1 - 0.5, 1e-6);
}

TEST(LocalMap, SegmentFreeNeedsKnownFreeCellsWithClearance) {
  const GridGeometry g = geometry({30, 10, 10}, 0.1, Eigen::Vector3d::Zero());
  std::vector<CellState> cells(g.cell_count(), CellState::kFree);
  cells[g.index({20, 5, 5})] = CellState::kOccupied;
  cells[g.index({5, 1, 5})] = CellState::kUnknown;
  const LocalMap map(g, cells, 0.0);
  const Eigen::Vector3d a(0.25, 0.55, 0.55), b(2.95, 0.55, 0.55);
  EXPECT_FALSE(map.segment_free(a, b));                                        // through the obstacle
  EXPECT_TRUE(map.segment_free(a, Eigen::Vector3d(1.95, 0.55, 0.55)));          // stops before it
  EXPECT_TRUE(map.segment_free(Eigen::Vector3d(0.25, 0.85, 0.55), Eigen::Vector3d(2.95, 0.85, 0.55)));
  EXPECT_FALSE(map.segment_free(Eigen::Vector3d(0.55, 0.05, 0.55), Eigen::Vector3d(0.55, 0.35, 0.55)));  // unknown
  EXPECT_FALSE(map.segment_free(a, Eigen::Vector3d(3.5, 0.55, 0.55)));          // leaves the grid
  // A 0.25 m vehicle does not pass 0.2 m beside the obstacle.
  const LocalMap inflated(g, cells, 0.25);
  EXPECT_FALSE(inflated.segment_free(Eigen::Vector3d(1.55, 0.35, 0.55), Eigen::Vector3d(2.95, 0.35, 0.55)));
  EXPECT_TRUE(inflated.segment_free(Eigen::Vector3d(0.95, 0.55, 0.55), Eigen::Vector3d(1.55, 0.55, 0.55)));
}

TEST(LocalMap, SegmentFreeWithoutTheFieldAgreesWithBruteForceAtEveryInflation) {
  // Radii whose clearance balls hold 1 to 485 cells, and one (0.6 m) past the ball's limit, where
  // the check goes through the field; none at a distance between centres (a tie, which the
  // field's float rounding decides); cells at the grid's edge, where the outside counts.
  const GridGeometry g = geometry({23, 19, 7}, 0.1, Eigen::Vector3d(0.3, -0.7, 0.0));
  std::mt19937 rng(29);
  const std::vector<CellState> cells = random_cells(g, 0.01, 0.98, rng);
  // The documented answer: the cell is free and its centre is farther than the radius from the
  // centre of every cell that is not free, the layer of cells round the grid included.
  auto clear_by_brute_force = [&](const Eigen::Vector3i& from, double radius) {
    if (cells[g.index(from)] != CellState::kFree) return false;
    double nearest = INFINITY;
    for (int axis = 0; axis < 3; ++axis) {
      nearest = std::min<double>(nearest, std::min(from[axis] + 1, g.size[axis] - from[axis]));
    }
    for (int64_t c = 0; c < g.cell_count(); ++c) {
      if (cells[c] == CellState::kFree) continue;
      const Eigen::Vector3i to(int(c % g.size.x()), int(c / g.size.x() % g.size.y()),
                               int(c / (int64_t(g.size.x()) * g.size.y())));
      nearest = std::min(nearest, (to - from).cast<double>().norm());
    }
    return nearest * g.resolution > radius;
  };
  int clear = 0, blocked = 0;
  for (const double radius : {0.0, 0.05, 0.11, 0.15, 0.19, 0.25, 0.29, 0.37, 0.49, 0.6}) {
    const LocalMap map(g, cells, radius);
    for (int k = 0; k < g.size.z(); ++k) {
      for (int j = 0; j < g.size.y(); ++j) {
        for (int i = 0; i < g.size.x(); ++i) {
          const Eigen::Vector3d p = g.centre_of({i, j, k});
          const bool expected = clear_by_brute_force({i, j, k}, radius);
          ASSERT_EQ(map.segment_free(p, p), expected) << i << " " << j << " " << k << " r " << radius;
          (expected ? clear : blocked)++;
        }
      }
    }
    // The field, once it exists, gives the same answers.
    map.free_distance(g.origin);
    for (int n = 0; n < 200; ++n) {
      const Eigen::Vector3i c(int(rng() % g.size.x()), int(rng() % g.size.y()), int(rng() % g.size.z()));
      EXPECT_EQ(map.segment_free(g.centre_of(c), g.centre_of(c)), clear_by_brute_force(c, radius));
    }
  }
  EXPECT_GT(clear, 1000);
  EXPECT_GT(blocked, 1000);
}

TEST(LocalMap, FieldsDoNotDependOnWhenOrWhetherTheOtherIsComputed) {
  // Rows longer than the transform's 32-cell search chunks, and a few far-apart obstacles, so
  // that both of its ways of finding minima take part.
  const GridGeometry g = geometry({37, 21, 9}, 0.1, Eigen::Vector3d(-1.3, 0.2, 0.05));
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  const std::vector<CellState> cells = random_cells(g, 0.004, 0.9, rng);
  const LocalMap eager(g, cells, 0.12);
  eager.obstacle_distance(g.origin);  // both fields up front, as the constructor used to
  eager.free_distance(g.origin);
  const LocalMap untouched(g, cells, 0.12);
  LocalMap lazy = untouched;  // a copy before any field exists computes its own

  std::vector<Eigen::Vector3d> points;
  const Eigen::Vector3d extent = g.size.cast<double>() * g.resolution;
  for (int n = 0; n < 300; ++n) {
    points.push_back(g.origin +
                     Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(extent * 1.2) -
                     0.1 * extent);
  }
  // The lazy map: free_distance first, through segment checks.
  for (std::size_t n = 1; n < points.size(); ++n) {
    EXPECT_EQ(lazy.segment_free(points[n - 1], points[n]),
              eager.segment_free(points[n - 1], points[n]));
  }
  for (const Eigen::Vector3d& p : points) {
    const DistanceSample a = eager.obstacle_distance(p), b = lazy.obstacle_distance(p);
    EXPECT_EQ(a.distance, b.distance) << p.transpose();
    EXPECT_EQ(a.gradient, b.gradient) << p.transpose();
    const DistanceSample c = eager.free_distance(p), d = lazy.free_distance(p);
    EXPECT_EQ(c.distance, d.distance) << p.transpose();
    EXPECT_EQ(c.gradient, d.gradient) << p.transpose();
  }
  // The obstacle field alone, from a map whose free field never exists.
  const LocalMap obstacle_only = untouched;
  for (const Eigen::Vector3d& p : points) {
    EXPECT_EQ(obstacle_only.obstacle_distance(p).distance, eager.obstacle_distance(p).distance);
  }

  // And at cell centres both are the documented distances (brute force).
  auto nearest = [&](const Eigen::Vector3i& from, auto&& in_target, bool outside_counts) {
    double best = outside_counts ? INFINITY : g.size.cast<double>().norm();
    if (outside_counts) {
      for (int axis = 0; axis < 3; ++axis) {
        best = std::min<double>(best, std::min(from[axis] + 1, g.size[axis] - from[axis]));
      }
    }
    for (int64_t c = 0; c < g.cell_count(); ++c) {
      if (!in_target(cells[c])) continue;
      const Eigen::Vector3i to(int(c % g.size.x()), int(c / g.size.x() % g.size.y()),
                               int(c / (int64_t(g.size.x()) * g.size.y())));
      best = std::min(best, (to - from).cast<double>().norm());
    }
    return best * g.resolution;
  };
  auto occupied = [](CellState s) { return s == CellState::kOccupied; };
  auto not_occupied = [](CellState s) { return s != CellState::kOccupied; };
  auto free = [](CellState s) { return s == CellState::kFree; };
  auto not_free = [](CellState s) { return s != CellState::kFree; };
  for (int n = 0; n < 60; ++n) {
    const Eigen::Vector3i c(int(rng() % g.size.x()), int(rng() % g.size.y()),
                            int(rng() % g.size.z()));
    const Eigen::Vector3d p = g.centre_of(c);
    const CellState s = cells[g.index(c)];
    const double obstacle = occupied(s) ? g.resolution - nearest(c, not_occupied, true)
                                        : nearest(c, occupied, false);
    const double clearance = free(s) ? nearest(c, not_free, true)
                                     : g.resolution - nearest(c, free, false);
    EXPECT_NEAR(lazy.obstacle_distance(p).distance, obstacle - 0.12, 1e-5) << c.transpose();
    EXPECT_NEAR(lazy.free_distance(p).distance, clearance - 0.12, 1e-5) << c.transpose();
  }
}

TEST(GridGeometry, APointFarOutsideHasACellFarOutsideWithoutOverflow) {
  mpcde::local_map::GridGeometry grid;
  grid.origin = Eigen::Vector3d(-5, -5, 0);
  grid.size = Eigen::Vector3i(100, 100, 30);
  EXPECT_EQ(grid.cell_of(Eigen::Vector3d(0.05, -4.95, 2.95)), Eigen::Vector3i(50, 0, 29));
  for (const Eigen::Vector3d& far : {Eigen::Vector3d(-9.6e9, 0, 1), Eigen::Vector3d(0, 3e20, 1),
                                     Eigen::Vector3d(0, 0, std::nan(""))}) {
    EXPECT_FALSE(grid.contains(grid.cell_of(far))) << far.transpose();
  }
  EXPECT_EQ(grid.cell_of(Eigen::Vector3d(-9.6e9, 0, 1)).x(), -(1 << 30));
}

TEST(GridGeometry, ASegmentWalkVisitsEveryCellItCrossesWithItsIndex) {
  const GridGeometry g = geometry(Eigen::Vector3i(17, 11, 7), 0.1);
  std::mt19937 rng(3);
  // Ends inside and up to half a grid outside, so that walks enter and leave.
  std::uniform_real_distribution<double> x(-0.9, 1.8), y(1.5, 3.6), z(0.1, 1.6);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d a(x(rng), y(rng), z(rng)), b(x(rng), y(rng), z(rng));
    std::vector<Eigen::Vector3i> cells;
    for_each_cell_on_segment(g, a, b, [&](const Eigen::Vector3i& cell, int64_t index) {
      EXPECT_TRUE(g.contains(cell));
      EXPECT_EQ(index, g.index(cell)) << cell.transpose();
      cells.push_back(cell);
      return true;
    });
    std::vector<Eigen::Vector3i> cells_alone;
    for_each_cell_on_segment(g, a, b, [&](const Eigen::Vector3i& cell) {
      cells_alone.push_back(cell);
      return true;
    });
    EXPECT_EQ(cells, cells_alone);
    std::vector<int64_t> indices_alone;
    for_each_cell_on_segment(g, a, b, [&](int64_t index) {
      indices_alone.push_back(index);
      return true;
    });
    ASSERT_EQ(indices_alone.size(), cells.size());
    for (std::size_t n = 0; n < cells.size(); ++n) EXPECT_EQ(indices_alone[n], g.index(cells[n]));
    for (std::size_t n = 1; n < cells.size(); ++n) {  // face neighbours, one step at a time
      EXPECT_EQ((cells[n] - cells[n - 1]).cwiseAbs().sum(), 1);
    }
    // Brute force: every cell a fine sampling of the segment meets inside the grid is visited.
    for (int s = 0; s <= 4000; ++s) {
      const Eigen::Vector3i cell = g.cell_of(a + (b - a) * (s / 4000.0));
      if (!g.contains(cell)) continue;
      EXPECT_NE(std::find(cells.begin(), cells.end(), cell), cells.end())
          << "trial " << trial << " misses " << cell.transpose();
    }
  }
}
