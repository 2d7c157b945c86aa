// The queryable local map: the depth mapper's occupancy window with its two Euclidean signed
// distance fields. The mapper's own queries and every consumer of LOCAL_MAP go through this one
// class, so all of them see the same numbers for the same message.
#pragma once

#include "mpcde/local_map/grid.hpp"
#include "mpcde/local_map_t.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <vector>

namespace mpcde::local_map {

struct DistanceSample {
  double distance = 0;                                 // m
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();  // d distance / d position (m/m)
};

// Each distance field is computed in full (an exact Euclidean distance transform) by the first
// query that needs it and then kept, so that a consumer pays only for the field it uses. That
// makes the const queries not thread-safe: a map must not be queried from two threads at once
// (copies are independent).
class LocalMap {
 public:
  // The largest map accepted (cells), whatever its shape: 256 x 256 x 64.
  static constexpr int64_t kMaxCells = int64_t(1) << 22;

  // The inflation radius (m, the vehicle radius) is subtracted from every distance this map
  // reports. Throws std::invalid_argument on a malformed geometry, CELLS not holding its cells,
  // or a negative inflation.
  LocalMap(GridGeometry geometry, std::vector<CellState> cells, double inflation_radius_m);

  // Rebuilds the map a depth mapper published. Throws std::invalid_argument on a malformed
  // message (bad geometry, runs that do not cover the grid exactly, unknown cell states).
  static LocalMap from_message(const local_map_t& msg, double inflation_radius_m);
  local_map_t to_message(int64_t utime) const;

  const GridGeometry& geometry() const { return geometry_; }
  const std::vector<CellState>& cells() const { return cells_; }
  double inflation_radius() const { return inflation_radius_; }

  // kUnknown outside the grid.
  CellState state(const Eigen::Vector3i& cell) const;
  CellState state_at(const Eigen::Vector3d& p) const { return state(geometry_.cell_of(p)); }

  // Signed distance to the nearest occupied cell, minus the inflation radius, trilinear between
  // cell centres, with its gradient. The value of a cell: outside occupied cells, the distance
  // between centres to the nearest occupied one; inside, resolution minus the distance to the
  // nearest non-occupied centre (0 on a one-cell shell, negative deeper in; the outside of the
  // grid counts as unknown). With no occupied cell: the grid's diagonal. Beyond the box of cell
  // centres: the value at the nearest point of that box.
  DistanceSample obstacle_distance(const Eigen::Vector3d& p) const;
  // The paper's d_free: the same to the nearest cell that is occupied or unknown (inside those:
  // resolution minus the distance to the nearest free centre). The outside of the grid counts as
  // unknown, so the value is at most the distance to the grid's edge, and beyond the box of cell
  // centres it falls off with the distance to that box: no point outside is free.
  DistanceSample free_distance(const Eigen::Vector3d& p) const;

  // True when every cell the segment A-B crosses is free with a positive free_distance at its
  // centre (the inflated vehicle fits there); false if either end is outside the grid. Unless
  // free_distance's field exists already, it looks only at the cells within the inflation
  // radius, the same answer at a small share of the field's cost.
  bool segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

 private:
  DistanceSample interpolate(const std::vector<float>& field, const Eigen::Vector3d& p,
                             Eigen::Vector3d* outside_offset) const;
  // The fields, computed on first use.
  const std::vector<float>& obstacle_field() const;
  const std::vector<float>& free_field() const;
  // The offsets of the cells whose centres are nearer a cell's centre than free_distance's first
  // positive value: a free cell reads positive exactly when all of them are free cells. Empty
  // when the field is the cheaper way to tell (too many of them, or no cell can be positive).
  const std::vector<Eigen::Vector3i>& clearance_ball() const;
  bool clear_cell(const Eigen::Vector3i& cell, const std::vector<Eigen::Vector3i>& ball) const;

  GridGeometry geometry_;
  std::vector<CellState> cells_;
  double inflation_radius_;
  mutable std::vector<float> obstacle_distance_;  // m, per cell, before inflation; empty: not yet
  mutable std::vector<float> free_distance_;      // m, per cell, before inflation; empty: not yet
  mutable std::optional<std::vector<Eigen::Vector3i>> clearance_ball_;  // not yet: nullopt
};

// The run-length encoding of CELLS on GEOMETRY as a local_map_t (what LocalMap::to_message
// sends, without computing distance fields). Throws std::invalid_argument if they do not match.
local_map_t encode_local_map(const GridGeometry& geometry, const std::vector<CellState>& cells,
                             int64_t utime);

}  // namespace mpcde::local_map
