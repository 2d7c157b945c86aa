// Exact Euclidean distance transforms of a voxel grid, the core of LocalMap's distance fields.
#pragma once

#include "mpcde/cpu_build/cpu_build.hpp"
#include "mpcde/local_map/grid.hpp"

#include <cstdint>
#include <vector>

namespace mpcde::local_map {

// A set of cell states, one bit per state.
using StateSet = uint8_t;
constexpr StateSet state_set(CellState state) { return StateSet(1u << int(state)); }

// Both sides of SET at once: OUT[c] = the squared distance, in cells^2, from the centre of cell c
// to the nearest centre of a cell on the other side (from a cell whose state is in SET to one
// whose state is not, and the other way round), negated for cells in SET, so that the sign tells
// the side; +-infinity where the other side has no cell. The layer of cells just outside the grid
// is in SET if OUTSIDE_IN_SET, else not. Exact: the squares are whole numbers below 2^24.
// Separable: a 1-D distance along y, then along z and x the minimum over the line of
// (q - r)^2 plus the previous passes' value at r, found by searching outwards from the cell
// (32 cells of a row at a time, in SIMD lanes) or, where that would take long, by lower envelopes
// of parabolas (Felzenszwalb & Huttenlocher; Meijster et al.'s integer scan).
// BUILD picks the instruction set (every build gives the same values); without it, the one
// cpu_build::chosen_build() gave at the first call.
// Throws std::invalid_argument if CELLS does not hold SIZE's cells or a side exceeds kMaxGridSide.
void signed_squared_distance_transform(const Eigen::Vector3i& size,
                                       const std::vector<CellState>& cells, StateSet set,
                                       bool outside_in_set, std::vector<float>& out,
                                       cpu_build::Build build);
void signed_squared_distance_transform(const Eigen::Vector3i& size,
                                       const std::vector<CellState>& cells, StateSet set,
                                       bool outside_in_set, std::vector<float>& out);

}  // namespace mpcde::local_map
