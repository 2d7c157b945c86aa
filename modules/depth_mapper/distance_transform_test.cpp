#include "distance_transform.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace mpcde::depth_mapper;

namespace {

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

}  // namespace

TEST(DistanceTransform, MatchesBruteForceOnRandomGrids) {
  std::mt19937 rng(7);
  const std::vector<Eigen::Vector3i> sizes = {{1, 1, 1}, {7, 1, 1}, {1, 9, 3}, {13, 11, 6},
                                              {20, 17, 9}};
  for (const auto& size : sizes) {
    for (double occupied : {0.0, 0.01, 0.2}) {
      const auto cells = random_cells(size, occupied, 0.5, rng);
      for (bool outside : {false, true}) {
        for (StateSet features :
             {state_set(CellState::kOccupied),
              StateSet(state_set(CellState::kOccupied) | state_set(CellState::kUnknown)),
              state_set(CellState::kFree)}) {
          std::vector<int32_t> out;
          squared_distance_transform(size, cells, features, outside, out);
          EXPECT_EQ(out, brute_force(size, cells, features, outside))
              << "size " << size.transpose() << " occupied " << occupied << " outside "
              << outside << " features " << int(features);
        }
      }
    }
  }
}

TEST(DistanceTransform, RejectsMismatchedInput) {
  std::vector<int32_t> out;
  EXPECT_THROW(squared_distance_transform({2, 2, 2}, std::vector<CellState>(7), 1, false, out),
               std::invalid_argument);
  EXPECT_THROW(squared_distance_transform({kMaxGridSide + 1, 1, 1},
                                          std::vector<CellState>(kMaxGridSide + 1), 1, false, out),
               std::invalid_argument);
}
