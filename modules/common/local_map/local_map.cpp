#include "mpcde/local_map/local_map.hpp"

#include "mpcde/local_map/distance_transform.hpp"
#include "mpcde/runtime/messages.hpp"

#include <algorithm>
#include <cstring>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace mpcde::local_map {
namespace {

static_assert(int(CellState::kUnknown) == local_map_t::CELL_UNKNOWN &&
                  int(CellState::kFree) == local_map_t::CELL_FREE &&
                  int(CellState::kOccupied) == local_map_t::CELL_OCCUPIED,
              "CellState must carry local_map_t's CELL_ values");

void check_geometry(const GridGeometry& g) {
  if (!g.origin.allFinite() || !std::isfinite(g.resolution) || !(g.resolution > 0)) {
    throw std::invalid_argument("local map: origin and resolution must be finite, resolution > 0");
  }
  if ((g.size.array() < 1).any() || (g.size.array() > kMaxGridSide).any() ||
      g.cell_count() > LocalMap::kMaxCells) {
    throw std::invalid_argument("local map: size must be 1 to " + std::to_string(kMaxGridSide) +
                                " cells a side and " + std::to_string(LocalMap::kMaxCells) +
                                " cells in all");
  }
}

// A field's distance (m) for a squared distance between centres (cells^2): at most the grid's
// diagonal. Float, as the fields keep it, so that a check by other means reads the same value.
struct FieldMetres {
  explicit FieldMetres(const GridGeometry& g)
      : resolution(float(g.resolution)),
        diagonal(float(g.size.cast<double>().norm() * g.resolution)) {}
  float operator()(float squared) const {
    return std::min(std::sqrt(std::abs(squared)) * resolution, diagonal);
  }
  float resolution, diagonal;
};

// A ball of more cells than this is checked faster through the field.
constexpr int kMaxBallSquared = 25;

// Per cell, in metres: outside SET the distance between centres to the nearest cell of SET,
// inside it resolution minus the distance to the nearest cell outside it, the outside of the grid
// counting as in SET if OUTSIDE_IN_SET; the grid's diagonal where there is no such cell.
std::vector<float> signed_distance_field(const GridGeometry& g, const std::vector<CellState>& cells,
                                         StateSet set, bool outside_in_set) {
  std::vector<float> field;
  signed_squared_distance_transform(g.size, cells, set, outside_in_set, field);
  const FieldMetres metres_of(g);
  for (float& d : field) {
    const float metres = metres_of(d);
    d = d < 0 ? metres_of.resolution - metres : metres;
  }
  return field;
}

}  // namespace

LocalMap::LocalMap(GridGeometry geometry, std::vector<CellState> cells, double inflation_radius_m)
    : geometry_(geometry), cells_(std::move(cells)), inflation_radius_(inflation_radius_m) {
  check_geometry(geometry_);
  if (int64_t(cells_.size()) != geometry_.cell_count()) {
    throw std::invalid_argument("local map: " + std::to_string(cells_.size()) + " cells for a " +
                                std::to_string(geometry_.cell_count()) + "-cell grid");
  }
  if (!std::isfinite(inflation_radius_) || inflation_radius_ < 0) {
    throw std::invalid_argument("local map: inflation radius must be finite and >= 0");
  }
}

const std::vector<float>& LocalMap::obstacle_field() const {
  if (obstacle_distance_.empty()) {
    obstacle_distance_ =
        signed_distance_field(geometry_, cells_, state_set(CellState::kOccupied), false);
  }
  return obstacle_distance_;
}

const std::vector<float>& LocalMap::free_field() const {
  if (free_distance_.empty()) {
    free_distance_ = signed_distance_field(
        geometry_, cells_,
        StateSet(state_set(CellState::kOccupied) | state_set(CellState::kUnknown)), true);
  }
  return free_distance_;
}

LocalMap LocalMap::from_message(const local_map_t& msg, double inflation_radius_m) {
  GridGeometry g;
  g.origin = Eigen::Vector3d(msg.origin[0], msg.origin[1], msg.origin[2]);
  g.resolution = msg.resolution_m;
  g.size = Eigen::Vector3i(msg.size[0], msg.size[1], msg.size[2]);
  check_geometry(g);
  if (!array_consistent(msg.run_length, msg.num_runs) ||
      !array_consistent(msg.run_state, msg.num_runs)) {
    throw std::invalid_argument("local map: run arrays do not hold num_runs entries");
  }
  const int64_t total = g.cell_count();
  std::vector<CellState> cells;
  cells.reserve(total);
  for (int32_t r = 0; r < msg.num_runs; ++r) {
    const int32_t length = msg.run_length[r];
    const int8_t state = msg.run_state[r];
    if (length < 1 || int64_t(cells.size()) + length > total) {
      throw std::invalid_argument("local map: run " + std::to_string(r) +
                                  " is empty or runs past the grid");
    }
    if (state != local_map_t::CELL_UNKNOWN && state != local_map_t::CELL_FREE &&
        state != local_map_t::CELL_OCCUPIED) {
      throw std::invalid_argument("local map: run " + std::to_string(r) + " has cell state " +
                                  std::to_string(state));
    }
    cells.insert(cells.end(), std::size_t(length), CellState(state));
  }
  if (int64_t(cells.size()) != total) {
    throw std::invalid_argument("local map: runs cover " + std::to_string(cells.size()) + " of " +
                                std::to_string(total) + " cells");
  }
  return LocalMap(g, std::move(cells), inflation_radius_m);
}

local_map_t encode_local_map(const GridGeometry& geometry, const std::vector<CellState>& cells,
                             int64_t utime) {
  check_geometry(geometry);
  if (int64_t(cells.size()) != geometry.cell_count()) {
    throw std::invalid_argument("encode_local_map: cells do not match the geometry");
  }
  std::vector<int32_t> lengths;
  std::vector<int8_t> states;
  static_assert(sizeof(CellState) == 1);
  for (std::size_t begin = 0; begin < cells.size();) {
    const CellState state = cells[begin];
    std::size_t end = begin + 1;
    // Eight cells at a time while they all match: most runs are long.
    const uint64_t eight = 0x0101010101010101ull * uint8_t(state);
    for (uint64_t word; end + 8 <= cells.size(); end += 8) {
      std::memcpy(&word, &cells[end], 8);
      if (word != eight) break;
    }
    while (end < cells.size() && cells[end] == state) ++end;
    lengths.push_back(int32_t(end - begin));
    states.push_back(int8_t(state));
    begin = end;
  }
  local_map_t msg{};
  msg.utime = utime;
  for (int axis = 0; axis < 3; ++axis) {
    msg.origin[axis] = geometry.origin[axis];
    msg.size[axis] = geometry.size[axis];
  }
  msg.resolution_m = geometry.resolution;
  set_array(msg.run_length, msg.num_runs, std::move(lengths));
  set_array(msg.run_state, msg.num_runs, std::move(states));
  return msg;
}

local_map_t LocalMap::to_message(int64_t utime) const {
  return encode_local_map(geometry_, cells_, utime);
}

CellState LocalMap::state(const Eigen::Vector3i& cell) const {
  return geometry_.contains(cell) ? cells_[geometry_.index(cell)] : CellState::kUnknown;
}

DistanceSample LocalMap::interpolate(const std::vector<float>& field, const Eigen::Vector3d& p,
                                     Eigen::Vector3d* outside_offset) const {
  // u: position in cell-centre units (centre of cell c at u = c), clamped to the centres' box.
  const Eigen::Vector3d u = (p - geometry_.origin) / geometry_.resolution -
                            Eigen::Vector3d::Constant(0.5);
  const Eigen::Vector3d last = (geometry_.size - Eigen::Vector3i::Ones()).cast<double>();
  const Eigen::Vector3d inside = u.cwiseMax(Eigen::Vector3d::Zero()).cwiseMin(last);
  *outside_offset = (u - inside) * geometry_.resolution;

  Eigen::Vector3i base, next;
  Eigen::Vector3d t;
  for (int axis = 0; axis < 3; ++axis) {
    base[axis] = std::min(int(std::floor(inside[axis])), std::max(geometry_.size[axis] - 2, 0));
    next[axis] = std::min(base[axis] + 1, geometry_.size[axis] - 1);
    t[axis] = inside[axis] - base[axis];
  }
  double corner[2][2][2];
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      for (int dx = 0; dx < 2; ++dx) {
        const Eigen::Vector3i c(dx ? next.x() : base.x(), dy ? next.y() : base.y(),
                                dz ? next.z() : base.z());
        corner[dz][dy][dx] = field[geometry_.index(c)];
      }
    }
  }
  // Interpolate along x, then y, then z, keeping the partial derivatives of each stage.
  double along_x[2][2], along_x_dx[2][2];
  for (int dz = 0; dz < 2; ++dz) {
    for (int dy = 0; dy < 2; ++dy) {
      const double a = corner[dz][dy][0], b = corner[dz][dy][1];
      along_x[dz][dy] = a + t.x() * (b - a);
      along_x_dx[dz][dy] = b - a;
    }
  }
  double along_y[2], along_y_dx[2], along_y_dy[2];
  for (int dz = 0; dz < 2; ++dz) {
    along_y[dz] = along_x[dz][0] + t.y() * (along_x[dz][1] - along_x[dz][0]);
    along_y_dx[dz] = along_x_dx[dz][0] + t.y() * (along_x_dx[dz][1] - along_x_dx[dz][0]);
    along_y_dy[dz] = along_x[dz][1] - along_x[dz][0];
  }
  DistanceSample sample;
  sample.distance = along_y[0] + t.z() * (along_y[1] - along_y[0]) - inflation_radius_;
  sample.gradient = Eigen::Vector3d(along_y_dx[0] + t.z() * (along_y_dx[1] - along_y_dx[0]),
                                    along_y_dy[0] + t.z() * (along_y_dy[1] - along_y_dy[0]),
                                    along_y[1] - along_y[0]) /
                    geometry_.resolution;
  // Clamped axes do not vary; a grid one cell thick does not vary along that axis either.
  for (int axis = 0; axis < 3; ++axis) {
    if (u[axis] != inside[axis] || geometry_.size[axis] == 1) sample.gradient[axis] = 0;
  }
  return sample;
}

DistanceSample LocalMap::obstacle_distance(const Eigen::Vector3d& p) const {
  Eigen::Vector3d outside;
  return interpolate(obstacle_field(), p, &outside);
}

DistanceSample LocalMap::free_distance(const Eigen::Vector3d& p) const {
  Eigen::Vector3d outside;
  DistanceSample sample = interpolate(free_field(), p, &outside);
  const double beyond = outside.norm();
  if (beyond > 0) {
    sample.distance -= beyond;
    sample.gradient -= outside / beyond;
  }
  return sample;
}

const std::vector<Eigen::Vector3i>& LocalMap::clearance_ball() const {
  if (clearance_ball_) return *clearance_ball_;
  clearance_ball_.emplace();
  // A free cell's field value comes from the squared distance to the nearest cell not free (the
  // outside counts), and grows with it: the first square that reads positive bounds the ball.
  const FieldMetres metres_of(geometry_);
  int squared = 0;
  while (squared <= kMaxBallSquared && !(metres_of(float(squared)) - inflation_radius_ > 0)) {
    ++squared;
  }
  if (squared > kMaxBallSquared) return *clearance_ball_;
  const int reach = int(std::ceil(std::sqrt(double(squared))));
  for (int z = -reach; z <= reach; ++z) {
    for (int y = -reach; y <= reach; ++y) {
      for (int x = -reach; x <= reach; ++x) {
        if (x * x + y * y + z * z < squared) clearance_ball_->emplace_back(x, y, z);
      }
    }
  }
  return *clearance_ball_;
}

bool LocalMap::clear_cell(const Eigen::Vector3i& cell,
                          const std::vector<Eigen::Vector3i>& ball) const {
  // A cell of the ball outside the grid has a cell of the outside layer at least as near.
  return std::all_of(ball.begin(), ball.end(), [&](const Eigen::Vector3i& offset) {
    const Eigen::Vector3i near = cell + offset;
    return geometry_.contains(near) && cells_[geometry_.index(near)] == CellState::kFree;
  });
}

bool LocalMap::segment_free(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  if (!geometry_.contains(geometry_.cell_of(a)) || !geometry_.contains(geometry_.cell_of(b))) {
    return false;
  }
  const std::vector<Eigen::Vector3i>* ball = free_distance_.empty() ? &clearance_ball() : nullptr;
  if (ball && ball->empty()) ball = nullptr;
  const std::vector<float>* free_distance = ball ? nullptr : &free_field();
  bool free = true;
  for_each_cell_on_segment(geometry_, a, b, [&](const Eigen::Vector3i& cell) {
    if (ball) {
      free = clear_cell(cell, *ball);
    } else {
      const int64_t c = geometry_.index(cell);
      free = cells_[c] == CellState::kFree && (*free_distance)[c] - inflation_radius_ > 0;
    }
    return free;
  });
  return free;
}

}  // namespace mpcde::local_map
