#include "mpcde/local_map/distance_transform.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>

using namespace mpcde::local_map;
namespace cpu_build = mpcde::cpu_build;

namespace {

constexpr int32_t kNoFeature = std::numeric_limits<int32_t>::max();

// Brute force: the squared distance from every cell to the nearest feature.
std::vector<int32_t> brute_force(const Eigen::Vector3i& size, const std::vector<CellState>& cells,
                                 StateSet features, bool outside_is_feature) {
  std::vector<int32_t> out(cells.size(), kNoFeature);
  GridGeometry g;
  g.size = size;
  for (int k = 0; k < size.z(); ++k) {
    for (int j = 0; j < size.y(); ++j) {
      for (int i = 0; i < size.x(); ++i) {
        const Eigen::Vector3i c(i, j, k);
        int32_t best = kNoFeature;
        if (outside_is_feature) {
          for (int axis = 0; axis < 3; ++axis) {
            const int to_edge = std::min(c[axis] + 1, size[axis] - c[axis]);
            best = std::min(best, to_edge * to_edge);
          }
        }
        for (int64_t f = 0; f < int64_t(cells.size()); ++f) {
          if (!(state_set(cells[f]) & features)) continue;
          const Eigen::Vector3i fc(int(f % size.x()), int(f / size.x() % size.y()),
                                   int(f / (int64_t(size.x()) * size.y())));
          best = std::min(best, int32_t((fc - c).squaredNorm()));
        }
        out[g.index(c)] = best;
      }
    }
  }
  return out;
}

std::vector<CellState> random_cells(const Eigen::Vector3i& size, double occupied, double free,
                                    std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<CellState> cells(size.prod());
  for (auto& c : cells) {
    const double x = u(rng);
    c = x < occupied ? CellState::kOccupied : x < occupied + free ? CellState::kFree
                                                                  : CellState::kUnknown;
  }
  return cells;
}

// The transform for SET, both sides, from the one-sided brute force: cells in SET measure to the
// cells (and the outside, where it is) not in SET, negated.
std::vector<float> signed_brute_force(const Eigen::Vector3i& size,
                                      const std::vector<CellState>& cells, StateSet set,
                                      bool outside_in_set) {
  const StateSet rest = StateSet(~set & 7);
  const std::vector<int32_t> to_set = brute_force(size, cells, set, outside_in_set);
  const std::vector<int32_t> to_rest = brute_force(size, cells, rest, !outside_in_set);
  auto as_float = [](int32_t d) { return d == kNoFeature ? INFINITY : float(d); };
  std::vector<float> out(cells.size());
  for (std::size_t c = 0; c < cells.size(); ++c) {
    out[c] = state_set(cells[c]) & set ? -as_float(to_rest[c]) : as_float(to_set[c]);
  }
  return out;
}

void expect_matches_brute_force(const Eigen::Vector3i& size, const std::vector<CellState>& cells,
                                const std::string& what) {
  for (bool outside : {false, true}) {
    for (StateSet set :
         {state_set(CellState::kOccupied),
          StateSet(state_set(CellState::kOccupied) | state_set(CellState::kUnknown)),
          state_set(CellState::kFree)}) {
      const std::vector<float> expected = signed_brute_force(size, cells, set, outside);
      // Every build this CPU runs: their instructions differ, their values must not.
      for (const cpu_build::Build build : cpu_build::builds_here()) {
        std::vector<float> out;
        signed_squared_distance_transform(size, cells, set, outside, out, build);
        EXPECT_EQ(out, expected) << what << ", size " << size.transpose() << ", outside in set "
                                 << outside << ", set " << int(set) << ", build "
                                 << cpu_build::build_name(build);
      }
    }
  }
}

}  // namespace

TEST(DistanceTransform, MatchesBruteForceOnRandomGrids) {
  std::mt19937 rng(7);
  // Rows shorter than a search chunk (32 cells) go by lower envelopes alone; one layer, like the
  // yaw planner's maps, has no search along z.
  const std::vector<Eigen::Vector3i> sizes = {{1, 1, 1},   {7, 1, 1},   {1, 9, 3},  {13, 11, 6},
                                              {20, 17, 9}, {16, 3, 30}, {37, 3, 4}, {40, 9, 1},
                                              {70, 3, 5}};
  for (const auto& size : sizes) {
    for (double occupied : {0.0, 0.01, 0.2}) {
      expect_matches_brute_force(size, random_cells(size, occupied, 0.5, rng),
                                 "occupied " + std::to_string(occupied));
    }
  }
}

TEST(DistanceTransform, MatchesBruteForceWhereSearchesRunLong) {
  // Long lines with few cells of one side: searches beyond 40 cells give way to lower envelopes,
  // for some chunks of a row (or of columns) and not for others.
  std::mt19937 rng(11);
  for (const Eigen::Vector3i& size : {Eigen::Vector3i(130, 3, 4), Eigen::Vector3i(33, 1, 90)}) {
    for (double occupied : {0.003, 0.02}) {
      expect_matches_brute_force(size, random_cells(size, occupied, 0.99 - occupied, rng),
                                 "occupied " + std::to_string(occupied));
    }
  }
}

TEST(DistanceTransform, OneSideOnlyHasNothingToMeasureTo) {
  const Eigen::Vector3i size(18, 4, 3);
  std::vector<float> out;
  // Every cell and the outside in the set: nothing outside it.
  signed_squared_distance_transform(size, std::vector<CellState>(size.prod()),
                                    state_set(CellState::kUnknown), true, out);
  EXPECT_EQ(out, std::vector<float>(size.prod(), -INFINITY));
  // No cell in the set, nor the outside.
  signed_squared_distance_transform(size, std::vector<CellState>(size.prod(), CellState::kFree),
                                    state_set(CellState::kOccupied), false, out);
  EXPECT_EQ(out, std::vector<float>(size.prod(), INFINITY));
  // No cell in the set, but the outside is: the distance to the grid's edge.
  signed_squared_distance_transform(size, std::vector<CellState>(size.prod(), CellState::kFree),
                                    state_set(CellState::kOccupied), true, out);
  EXPECT_EQ(out[0], 1.0f);
  GridGeometry g;
  g.size = size;
  EXPECT_EQ(out[g.index({8, 2, 1})], 4.0f);  // 2 cells from the outside along y
}

TEST(DistanceTransform, RejectsMismatchedInput) {
  std::vector<float> out;
  EXPECT_THROW(
      signed_squared_distance_transform({2, 2, 2}, std::vector<CellState>(7), 1, false, out),
      std::invalid_argument);
  EXPECT_THROW(signed_squared_distance_transform({kMaxGridSide + 1, 1, 1},
                                                 std::vector<CellState>(kMaxGridSide + 1), 1,
                                                 false, out),
               std::invalid_argument);
}
