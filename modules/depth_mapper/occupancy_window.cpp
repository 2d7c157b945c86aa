#include "mpcde/depth_mapper/occupancy_window.hpp"

#include "mpcde/local_map/local_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mpcde::depth_mapper {
namespace {

constexpr float kNeverObserved = std::numeric_limits<float>::quiet_NaN();
// A ray walking back to the camera stops after this many cells in a row that other rays of the
// frame updated (as in Voxblox's fast integrator).
constexpr int kMergedRayCells = 3;

float log_odds(double probability) { return float(std::log(probability / (1 - probability))); }

// The lattice cell holding COORDINATE along one axis (cell n is centred on n * resolution).
int lattice_index(double coordinate, double resolution) {
  return int(std::floor(coordinate / resolution + 0.5));
}

}  // namespace

OccupancyWindow::OccupancyWindow(const WindowShape& shape, const OccupancyModel& m) {
  if (!(0 < m.min && m.min < m.miss && m.miss < 0.5 && 0.5 < m.hit && m.hit < m.max &&
        m.max < 1 && m.min <= m.free && m.free < m.occupied && m.occupied <= m.max)) {
    throw std::invalid_argument(
        "occupancy model: needs 0 < min < miss < 0.5 < hit < max < 1 and "
        "min <= free < occupied <= max");
  }
  if (!(shape.resolution_m > 0) || !std::isfinite(shape.resolution_m) ||
      !std::isfinite(shape.xy_m) || !std::isfinite(shape.lowest_z_m) ||
      !std::isfinite(shape.highest_z_m)) {
    throw std::invalid_argument("occupancy window: resolution, side and heights must be finite");
  }
  const double xy_cells = std::round(shape.xy_m / shape.resolution_m);
  const double lowest = std::round(shape.lowest_z_m / shape.resolution_m);
  const double layers = std::round(shape.highest_z_m / shape.resolution_m) - lowest + 1;
  if (!(xy_cells >= 1 && xy_cells <= local_map::kMaxGridSide && layers >= 1 && layers <= local_map::kMaxGridSide &&
        xy_cells * xy_cells * layers <= double(local_map::LocalMap::kMaxCells))) {
    throw std::invalid_argument("occupancy window: empty, or larger than a local_map::LocalMap may be");
  }
  geometry_.resolution = shape.resolution_m;
  geometry_.size = Eigen::Vector3i(int(xy_cells), int(xy_cells), int(layers));
  min_cell_ = Eigen::Vector2i(-geometry_.size.x() / 2, -geometry_.size.y() / 2);
  geometry_.origin = Eigen::Vector3d(min_cell_.x() - 0.5, min_cell_.y() - 0.5, lowest - 0.5) *
                     shape.resolution_m;
  hit_ = log_odds(m.hit);
  miss_ = log_odds(m.miss);
  min_ = log_odds(m.min);
  max_ = log_odds(m.max);
  occupied_ = log_odds(m.occupied);
  free_ = log_odds(m.free);
  cells_.assign(geometry_.cell_count(), Cell{kNeverObserved, 0});
}

void OccupancyWindow::centre_on(const Eigen::Vector3d& p) {
  const Eigen::Vector2i wanted(lattice_index(p.x(), geometry_.resolution) - geometry_.size.x() / 2,
                               lattice_index(p.y(), geometry_.resolution) - geometry_.size.y() / 2);
  const Eigen::Vector2i shift = wanted - min_cell_;
  if (shift.isZero()) return;
  const int nx = geometry_.size.x(), ny = geometry_.size.y(), nz = geometry_.size.z();
  std::vector<Cell> moved(cells_.size(), Cell{kNeverObserved, 0});
  // New cell (i, j) is old cell (i + shift.x, j + shift.y): copy the overlap row by row.
  const int i_begin = std::max(0, -shift.x()), i_end = std::min(nx, nx - shift.x());
  const int j_begin = std::max(0, -shift.y()), j_end = std::min(ny, ny - shift.y());
  for (int k = 0; k < nz && i_begin < i_end; ++k) {
    for (int j = j_begin; j < j_end; ++j) {
      const auto from = cells_.begin() + geometry_.index({i_begin + shift.x(), j + shift.y(), k});
      std::copy(from, from + (i_end - i_begin), moved.begin() + geometry_.index({i_begin, j, k}));
    }
  }
  cells_.swap(moved);
  min_cell_ = wanted;
  geometry_.origin.head<2>() = (min_cell_.cast<double>().array() - 0.5) * geometry_.resolution;
}

void OccupancyWindow::mark(Cell& cell, float log_odds_change) const {
  const float before = std::isnan(cell.log_odds) ? 0.0f : cell.log_odds;
  cell.log_odds = std::clamp(before + log_odds_change, min_, max_);
  cell.last_frame = frame_;
}

void OccupancyWindow::integrate(const Eigen::Vector3d& origin,
                                const std::vector<Eigen::Vector3f>& hits,
                                const std::vector<Eigen::Vector3f>& clears) {
  if (++frame_ == 0) {  // the counter wrapped: forget the old frames
    for (Cell& cell : cells_) cell.last_frame = 0;
    frame_ = 1;
  }
  for (const Eigen::Vector3f& hit : hits) {
    const Eigen::Vector3i cell = geometry_.cell_of(hit.cast<double>());
    if (!geometry_.contains(cell)) continue;
    Cell& c = cells_[geometry_.index(cell)];
    if (c.last_frame != frame_) mark(c, hit_);
  }
  // Rays are walked from their end towards the camera and stop once they run into cells that
  // rays of this frame already updated: near the camera the rays bundle, and walking every one
  // to the end would visit the same cells again and again. Updated cells before the ray's first
  // own update (returns around its end) do not count.
  auto walk_back = [&](const Eigen::Vector3f& end, bool end_is_return) {
    // The walk visits cells of the grid only: an end cell outside it is none of them.
    const Eigen::Vector3i end_cell = geometry_.cell_of(end.cast<double>());
    const int64_t end_index = end_is_return && geometry_.contains(end_cell) ? geometry_.index(end_cell) : -1;
    bool updated_any = false;
    int merged = 0;
    local_map::for_each_cell_on_segment(geometry_, end.cast<double>(), origin, [&](int64_t index) {
      if (index == end_index) return true;
      Cell& c = cells_[index];
      if (c.last_frame == frame_) return !updated_any || ++merged < kMergedRayCells;
      updated_any = true;
      merged = 0;
      if (end_is_return || !(c.log_odds >= occupied_)) {
        mark(c, miss_);
      } else {
        c.last_frame = frame_;  // no-return rays keep occupied cells as they are
      }
      return true;
    });
  };
  for (const Eigen::Vector3f& hit : hits) walk_back(hit, true);
  for (const Eigen::Vector3f& clear : clears) walk_back(clear, false);
}

local_map::CellState OccupancyWindow::classify(float l) const {
  if (l >= occupied_) return local_map::CellState::kOccupied;
  if (l <= free_) return local_map::CellState::kFree;
  return local_map::CellState::kUnknown;  // also NaN: never observed
}

local_map::CellState OccupancyWindow::state(const Eigen::Vector3i& cell) const {
  return geometry_.contains(cell) ? classify(cells_[geometry_.index(cell)].log_odds)
                                   : local_map::CellState::kUnknown;
}

std::vector<local_map::CellState> OccupancyWindow::states() const {
  std::vector<local_map::CellState> out(cells_.size());
  std::transform(cells_.begin(), cells_.end(), out.begin(),
                 [this](const Cell& c) { return classify(c.log_odds); });
  return out;
}

}  // namespace mpcde::depth_mapper
