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

// Scrolls CELLS (SIZE's grid) in place so that new cell (i, j, k) holds old (i + shift.x,
// j + shift.y, k), and the cells scrolled in hold FILL. The old cell lies a fixed distance along
// the vector from the new; moving the rows in that direction's order reads each old row before
// it is overwritten.
template <class T>
void scroll(std::vector<T>& cells, const Eigen::Vector3i& size, const Eigen::Vector2i& shift, const T& fill) {
  const int nx = size.x(), ny = size.y(), nz = size.z();
  const int i_begin = std::max(0, -shift.x()), i_end = std::min(nx, nx - shift.x());
  const int j_begin = std::max(0, -shift.y()), j_end = std::min(ny, ny - shift.y());
  if (i_begin >= i_end || j_begin >= j_end) {
    std::fill(cells.begin(), cells.end(), fill);
    return;
  }
  const int64_t offset = shift.x() + int64_t(nx) * shift.y();
  const int64_t rows = int64_t(ny) * nz;
  for (int64_t n = 0; n < rows; ++n) {
    const int64_t row = offset > 0 ? n : rows - 1 - n;
    const int j = int(row % ny);
    const auto begin = cells.begin() + row * nx;
    if (j < j_begin || j >= j_end) {
      std::fill(begin, begin + nx, fill);
      continue;
    }
    // The old row may overlap the new one (shift.y 0): copied in the direction that reads first.
    const auto from = begin + i_begin + offset;
    if (offset > 0) {
      std::move(from, from + (i_end - i_begin), begin + i_begin);
    } else {
      std::move_backward(from, from + (i_end - i_begin), begin + i_end);
    }
    std::fill(begin, begin + i_begin, fill);
    std::fill(begin + i_end, begin + nx, fill);
  }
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
  states_.assign(cells_.size(), local_map::CellState::kUnknown);
}

void OccupancyWindow::centre_on(const Eigen::Vector3d& p) {
  const Eigen::Vector2i wanted(lattice_index(p.x(), geometry_.resolution) - geometry_.size.x() / 2,
                               lattice_index(p.y(), geometry_.resolution) - geometry_.size.y() / 2);
  const Eigen::Vector2i shift = wanted - min_cell_;
  if (shift.isZero()) return;
  scroll(cells_, geometry_.size, shift, Cell{kNeverObserved, 0});
  scroll(states_, geometry_.size, shift, local_map::CellState::kUnknown);
  min_cell_ = wanted;
  geometry_.origin.head<2>() = (min_cell_.cast<double>().array() - 0.5) * geometry_.resolution;
}

void OccupancyWindow::mark(int64_t index, float log_odds_change) {
  Cell& cell = cells_[std::size_t(index)];
  const float before = std::isnan(cell.log_odds) ? 0.0f : cell.log_odds;
  cell.log_odds = std::clamp(before + log_odds_change, min_, max_);
  cell.last_frame = frame_;
  states_[std::size_t(index)] = classify(cell.log_odds);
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
    const int64_t index = geometry_.index(cell);
    if (cells_[std::size_t(index)].last_frame != frame_) mark(index, hit_);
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
        mark(index, miss_);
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
  return geometry_.contains(cell) ? states_[std::size_t(geometry_.index(cell))] : local_map::CellState::kUnknown;
}

}  // namespace mpcde::depth_mapper
