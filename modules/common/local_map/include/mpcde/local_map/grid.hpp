// The geometry of the local map's voxel grid and the walk along a segment through it, shared by
// the depth mapper (ray casting) and every consumer of its map (segment checks).
#pragma once

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <type_traits>
#include <utility>

namespace mpcde::local_map {

// The longest side, in cells, of any map.
inline constexpr int kMaxGridSide = 1024;

// The values of local_map_t's CELL_ constants (checked where messages are encoded).
enum class CellState : int8_t { kUnknown = 0, kFree = 1, kOccupied = 2 };

// Cell (i, j, k) covers origin + resolution * [i, i+1) x [j, j+1) x [k, k+1); cells are stored
// with i fastest, then j, then k (the order of local_map_t).
struct GridGeometry {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // m, minimum corner of cell (0, 0, 0)
  double resolution = 0.1;                           // m, cell edge
  Eigen::Vector3i size = Eigen::Vector3i::Zero();    // cells along x, y, z

  int64_t cell_count() const { return int64_t(size.x()) * size.y() * size.z(); }
  bool contains(const Eigen::Vector3i& cell) const {
    return (cell.array() >= 0).all() && (cell.array() < size.array()).all();
  }
  int64_t index(const Eigen::Vector3i& cell) const {
    return cell.x() + int64_t(size.x()) * (cell.y() + int64_t(size.y()) * cell.z());
  }
  // The cell holding P; it may lie outside the grid. A point farther than 2^30 cells (or not a
  // number) gets a cell that far out: outside any grid, and no int overflow (found by fuzzing).
  Eigen::Vector3i cell_of(const Eigen::Vector3d& p) const {
    constexpr double kFar = double(1 << 30);
    const Eigen::Array3d cells = ((p - origin) / resolution).array().floor();
    return cells.isNaN().select(Eigen::Array3d::Constant(kFar), cells.min(kFar).max(-kFar)).cast<int>();
  }
  Eigen::Vector3d centre_of(const Eigen::Vector3i& cell) const {
    return origin + (cell.cast<double>().array() + 0.5).matrix() * resolution;
  }
};

// The part of segment A-B inside the grid, as the range [t_enter, t_leave] of t in A + t (B - A),
// within [0, 1]; nullopt when the segment misses the grid.
inline std::optional<std::pair<double, double>> segment_inside(const GridGeometry& grid,
                                                               const Eigen::Vector3d& a,
                                                               const Eigen::Vector3d& b) {
  const Eigen::Vector3d p = (a - grid.origin) / grid.resolution;  // in cell units
  const Eigen::Vector3d d = (b - a) / grid.resolution;
  double t_enter = 0, t_leave = 1;
  for (int axis = 0; axis < 3; ++axis) {
    const double extent = grid.size[axis];
    if (std::abs(d[axis]) < 1e-12) {
      if (p[axis] < 0 || p[axis] >= extent) return std::nullopt;
      continue;
    }
    double t0 = -p[axis] / d[axis], t1 = (extent - p[axis]) / d[axis];
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_leave = std::min(t_leave, t1);
  }
  if (t_enter > t_leave) return std::nullopt;
  return std::make_pair(t_enter, t_leave);
}

// Calls visit(cell) for every grid cell the segment A-B passes through, in order from A to B
// (Amanatides & Woo); the part of the segment outside the grid is skipped. Stops early when
// visit returns false. A visitor taking (cell, index) also gets the cell's grid.index(), stepped
// along with the cell rather than recomputed; one that takes only an int64_t index (and not a
// cell) gets only that, and the walk then keeps the cell out of memory.
template <class Visit>
void for_each_cell_on_segment(const GridGeometry& grid, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b, Visit&& visit) {
  const auto inside = segment_inside(grid, a, b);
  if (!inside) return;
  const auto [t_enter, t_leave] = *inside;
  // In cell units, where cell c covers [c, c + 1).
  const Eigen::Vector3d p = (a - grid.origin) / grid.resolution;
  const Eigen::Vector3d d = (b - a) / grid.resolution;

  const Eigen::Vector3i last_cell = grid.size - Eigen::Vector3i::Ones();
  auto clamped_cell = [&](const Eigen::Vector3d& q) -> Eigen::Vector3i {
    return q.array().floor().cast<int>().max(0).min(last_cell.array());
  };
  const Eigen::Vector3d start = p + t_enter * d;
  Eigen::Vector3i cell = clamped_cell(start);
  const Eigen::Vector3i end = clamped_cell(p + t_leave * d);

  int step[3];
  double t_next[3], t_delta[3];  // in units of the segment parameter t
  constexpr double kNever = std::numeric_limits<double>::infinity();
  for (int axis = 0; axis < 3; ++axis) {
    step[axis] = d[axis] > 0 ? 1 : (d[axis] < 0 ? -1 : 0);
    if (step[axis] == 0) {
      t_next[axis] = t_delta[axis] = kNever;
      continue;
    }
    const double boundary = cell[axis] + (step[axis] > 0 ? 1 : 0);
    t_next[axis] = t_enter + (boundary - start[axis]) / d[axis];
    t_delta[axis] = std::abs(1.0 / d[axis]);
  }
  // Counting the steps, rather than comparing with the end cell, ends the walk even where
  // rounding picks a different axis at a corner.
  int steps = (end - cell).cwiseAbs().sum();
  const int64_t index_step[3] = {step[0], step[1] * int64_t(grid.size.x()),
                                 step[2] * int64_t(grid.size.x()) * grid.size.y()};
  int64_t index = grid.index(cell);
  // Each axis's state in its own variables: indexing them by a run-time axis kept them in memory.
  int x = cell.x(), y = cell.y(), z = cell.z();
  double tx = t_next[0], ty = t_next[1], tz = t_next[2];
  while (true) {
    if constexpr (std::is_invocable_v<Visit&, const Eigen::Vector3i&, int64_t>) {
      if (!visit(static_cast<const Eigen::Vector3i&>(Eigen::Vector3i(x, y, z)), index)) return;
    } else if constexpr (std::is_invocable_v<Visit&, const Eigen::Vector3i&>) {
      if (!visit(static_cast<const Eigen::Vector3i&>(Eigen::Vector3i(x, y, z)))) return;
    } else {
      if (!visit(index)) return;
    }
    if (steps-- <= 0) return;
    // The axis of the nearest boundary; on a tie the lower axis, x before y before z.
    if (tz < (ty < tx ? ty : tx)) {
      z += step[2];
      if (z < 0 || z > last_cell.z()) return;
      index += index_step[2];
      tz += t_delta[2];
    } else if (ty < tx) {
      y += step[1];
      if (y < 0 || y > last_cell.y()) return;
      index += index_step[1];
      ty += t_delta[1];
    } else {
      x += step[0];
      if (x < 0 || x > last_cell.x()) return;
      index += index_step[0];
      tx += t_delta[0];
    }
  }
}

}  // namespace mpcde::local_map
