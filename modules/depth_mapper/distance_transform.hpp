// Exact Euclidean distance transforms of a voxel grid, the core of LocalMap's distance fields.
#pragma once

#include "mpcde/depth_mapper/grid.hpp"

#include <cstdint>
#include <limits>
#include <vector>

namespace mpcde::depth_mapper {

// A set of cell states, one bit per state.
using StateSet = uint8_t;
constexpr StateSet state_set(CellState state) { return StateSet(1u << int(state)); }

// Cells farther than this from any feature: there is none in the grid.
inline constexpr int32_t kNoFeature = std::numeric_limits<int32_t>::max();

// OUT[c] = squared distance, in cells^2, from the centre of cell c to the nearest centre of a
// cell whose state is in FEATURES (0 on those cells), or kNoFeature. With OUTSIDE_IS_FEATURE the
// layer of cells just outside the grid counts as features too. Separable: a 1-D distance along
// x, then lower envelopes of parabolas along y and z (Felzenszwalb & Huttenlocher; Meijster et
// al.'s integer scan), exact.
// Throws std::invalid_argument if CELLS does not hold SIZE's cells or a side exceeds kMaxGridSide
// (below which the integer arithmetic is exact).
void squared_distance_transform(const Eigen::Vector3i& size, const std::vector<CellState>& cells,
                                StateSet features, bool outside_is_feature,
                                std::vector<int32_t>& out);

}  // namespace mpcde::depth_mapper
