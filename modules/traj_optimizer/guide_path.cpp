#include "mpcde/traj_optimizer/guide_path.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <queue>

namespace mpcde::traj_optimizer {
namespace {

// Node::state bits.
constexpr uint8_t kEvaluated = 1;  // kOpen and kUnknown are known
constexpr uint8_t kOpen = 2;       // traversable
constexpr uint8_t kUnknown = 4;
constexpr uint8_t kClosed = 8;
constexpr uint8_t kMeasured = 16;  // kBeyond is known
constexpr uint8_t kBeyond = 32;    // outside a bounded search's ellipsoid

constexpr double kScheduleStep = 0.1;  // s, between a neighbour's looked-up positions

// The 26 moves of the lattice in a fixed order (which of equal priorities the queue pops first
// depends on the order of pushes), each with its length in cells.
struct Move {
  Eigen::Vector3i offset;
  double cells;
};
const std::array<Move, 26> kMoves = [] {
  std::array<Move, 26> moves;
  std::size_t filled = 0;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const double cells = std::sqrt(double(dx * dx + dy * dy + dz * dz));
        moves[filled++] = {Eigen::Vector3i(dx, dy, dz), cells};
      }
    }
  }
  return moves;
}();

struct QueueEntry {
  float priority;
  int32_t index;
  bool operator>(const QueueEntry& other) const { return priority > other.priority; }
};

}  // namespace

Eigen::Vector3i GuidePathSearch::cell_of(int64_t index) const {
  const int64_t nx = window_.size.x(), ny = window_.size.y();
  return Eigen::Vector3i(int(index % nx), int((index / nx) % ny), int(index / (nx * ny)));
}

GuidePathSearch::Node& GuidePathSearch::touch(int64_t index) {
  Node& node = nodes_[std::size_t(index)];
  if (node.search_id != search_id_) node = Node{std::numeric_limits<float>::infinity(), -1, search_id_, 0};
  return node;
}

bool GuidePathSearch::in_window(const Eigen::Vector3i& cell) const {
  return (cell.array() >= 0).all() && (cell.array() < window_.size.array()).all();
}

bool GuidePathSearch::is_open(Node& node, const Eigen::Vector3d& centre) const {
  if (!(node.state & kEvaluated)) {
    node.state |= kEvaluated;
    if (field_->distance(centre, nullptr) >= threshold_) node.state |= kOpen;
    if (field_->is_unknown(centre)) node.state |= kUnknown;
  }
  return node.state & kOpen;
}

GuidePathSearch::Node* GuidePathSearch::open_cell(const Eigen::Vector3i& cell) {
  if (!in_window(cell)) return nullptr;
  Node& node = touch(index_of(cell));
  return is_open(node, window_.cell_center(cell)) ? &node : nullptr;
}

bool GuidePathSearch::in_sight_of(const Eigen::Vector3i& cell, const Eigen::Vector3d& start) const {
  const Eigen::Vector3d from = window_.cell_center(cell);
  const Eigen::Vector3d way = start - from;
  const double length = way.norm();
  const double step = 0.5 * window_.resolution;
  for (double s = step; s < length; s += step) {
    if (field_->distance(from + (s / length) * way, nullptr) < 0) return false;
  }
  return true;
}

std::optional<Eigen::Vector3i> GuidePathSearch::nearest_open_cell(const Eigen::Vector3i& cell, int radius,
                                                                 const Eigen::Vector3d& start) {
  std::optional<Eigen::Vector3i> nearest;  // of all: the first shell's that has an open cell
  for (int r = 1; r <= radius; ++r) {
    std::optional<Eigen::Vector3i> shell_nearest, shell_in_sight;
    int nearest_squared = std::numeric_limits<int>::max(), in_sight_squared = nearest_squared;
    for (int dz = -r; dz <= r; ++dz) {
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;  // the shell
          const int squared = dx * dx + dy * dy + dz * dz;
          if (squared >= nearest_squared && squared >= in_sight_squared) continue;
          const Eigen::Vector3i candidate = cell + Eigen::Vector3i(dx, dy, dz);
          if (!open_cell(candidate)) continue;
          if (squared < nearest_squared) {
            shell_nearest = candidate;
            nearest_squared = squared;
          }
          if (squared < in_sight_squared && in_sight_of(candidate, start)) {
            shell_in_sight = candidate;
            in_sight_squared = squared;
          }
        }
      }
    }
    if (shell_in_sight) return shell_in_sight;
    if (!nearest) nearest = shell_nearest;
  }
  return nearest;
}

void GuidePathSearch::schedule(const std::vector<PredictedNeighbour>& neighbours,
                               const Eigen::Vector3d& start) {
  // Long enough for any path through the window at its cost per metre.
  const double longest = (window_.max_corner() - window_.origin).norm() * (1 + params_.unknown_cost);
  const int steps = int(std::ceil(longest / speed_ / kScheduleStep));
  const Eigen::Vector3d metric(1, 1, std::sqrt(clearances_.ellipsoid_c));  // |E^1/2 d| < r: |d_z| < r sqrt(c)
  schedules_.clear();
  for (const PredictedNeighbour& n : neighbours) {
    Schedule s;
    for (int k = 0; k <= steps; ++k) s.positions.push_back(n.position_at(k * kScheduleStep, nullptr));
    s.required = std::min(n.clearance + clearances_.margin,
                          ellipsoidal_distance(start, s.positions.front(), clearances_.ellipsoid_c));
    s.min = s.max = s.positions.front();
    for (const Eigen::Vector3d& p : s.positions) {
      s.min = s.min.cwiseMin(p);
      s.max = s.max.cwiseMax(p);
    }
    s.min -= s.required * metric;
    s.max += s.required * metric;
    schedules_.push_back(std::move(s));
  }
}

bool GuidePathSearch::blocks(const Schedule& s, const Eigen::Vector3d& p, std::size_t step) const {
  if ((p.array() < s.min.array()).any() || (p.array() > s.max.array()).any()) return false;
  const std::size_t k = std::min(s.positions.size() - 1, step);
  return ellipsoidal_distance(p, s.positions[k], clearances_.ellipsoid_c) < s.required;
}

std::size_t GuidePathSearch::step_at(double cost) const {
  return std::size_t(cost / speed_ / kScheduleStep + 0.5);
}

bool GuidePathSearch::neighbour_in_way(const Eigen::Vector3d& p, double cost) const {
  const std::size_t step = step_at(cost);
  for (const Schedule& s : schedules_) {
    if (blocks(s, p, step)) return true;
  }
  return false;
}

bool GuidePathSearch::neighbour_holds(const Eigen::Vector3d& p, double earliest) const {
  if (schedules_.empty()) return false;
  std::size_t last = 0;  // the step after which every schedule stays at its last position
  for (const Schedule& s : schedules_) last = std::max(last, s.positions.size() - 1);
  for (std::size_t step = std::min(step_at(earliest), last); step <= last; ++step) {
    if (!std::any_of(schedules_.begin(), schedules_.end(), [&](const Schedule& s) { return blocks(s, p, step); })) {
      return false;
    }
  }
  return true;
}

std::optional<double> GuidePathSearch::unknown_along(const Eigen::Vector3d& a,
                                                     const Eigen::Vector3d& b,
                                                     double cost_at_a) const {
  const double length = (b - a).norm();
  const int steps = std::max(1, int(std::ceil(length / (0.5 * window_.resolution))));
  const double step = length / steps;
  double cost = cost_at_a, unknown = 0;
  for (int i = 1; i <= steps; ++i) {
    const Eigen::Vector3d p = a + (b - a) * (double(i) / steps);
    if (field_->distance(p, nullptr) < threshold_) return std::nullopt;
    const bool in_unknown = params_.unknown_cost > 0 && field_->is_unknown(p);  // else as free
    unknown += in_unknown ? step : 0.0;
    cost += step * (1 + (in_unknown ? params_.unknown_cost : 0.0));
    if (neighbour_in_way(p, cost)) return std::nullopt;
  }
  return unknown;
}

std::vector<Eigen::Vector3d> GuidePathSearch::shortcut(const std::vector<Eigen::Vector3d>& points,
                                                       const std::vector<double>& costs,
                                                       const std::vector<double>& unknown) const {
  // From each kept vertex, the farthest later vertex reachable in a straight line through no
  // more unknown space than the lattice path crosses: a shortcut never trades known space for
  // unknown. The slack absorbs the start and target lying off their cells' centres.
  const double slack = 0.5 * window_.resolution;
  std::vector<Eigen::Vector3d> kept{points.front()};
  std::size_t anchor = 0;
  while (anchor + 1 < points.size()) {
    std::size_t reach = anchor + 1;
    for (std::size_t next = anchor + 2; next < points.size(); ++next) {
      const auto crossed = unknown_along(points[anchor], points[next], costs[anchor]);
      if (!crossed || *crossed > unknown[next] - unknown[anchor] + slack) break;
      reach = next;
    }
    kept.push_back(points[reach]);
    anchor = reach;
  }
  return kept;
}

std::optional<GuidePath> GuidePathSearch::search(const DistanceField& field,
                                                 const Eigen::Vector3d& start,
                                                 const Eigen::Vector3d& target,
                                                 const std::vector<PredictedNeighbour>& neighbours,
                                                 double speed, double max_length) {
  field_ = &field;
  max_length_ = max_length;
  window_ = field.window();
  if (!window_.contains(start)) return std::nullopt;
  const double start_distance = field.distance(start, nullptr);
  if (start_distance <= 0) return std::nullopt;
  speed_ = speed;
  schedule(neighbours, start);
  const double least = std::min(clearances_.obstacle, start_distance);
  const double preferred = std::min(clearances_.obstacle + params_.gap_margin, start_distance);
  if (preferred > least) {
    auto wide = search_at(preferred, least, start, target, true);
    if (wide) return wide;
  }
  return search_at(least, least, start, target, std::isfinite(max_length));
}

std::optional<GuidePath> GuidePathSearch::search_at(double threshold, double target_threshold,
                                                    const Eigen::Vector3d& start,
                                                    const Eigen::Vector3d& target,
                                                    bool reaching_only) {
  const DistanceField& field = *field_;
  threshold_ = threshold;

  const std::size_t cells = std::size_t(window_.size.prod());
  if (nodes_.size() != cells || ++search_id_ == 0) {
    nodes_.assign(cells, Node{});
    search_id_ = 1;
  }
  const double res = window_.resolution;
  auto cell_at = [&](const Eigen::Vector3d& p) -> Eigen::Vector3i {
    const Eigen::Vector3i c = ((p - window_.origin) / res).array().floor().cast<int>();
    return c.cwiseMax(0).cwiseMin(window_.size - Eigen::Vector3i::Ones());
  };
  const Eigen::Vector3i start_cell = cell_at(start);
  Eigen::Vector3i goal_cell = cell_at(target);
  // The target itself must be clear, not only its cell's centre: the path ends on it. Its cell
  // is open by the target's threshold, so the gap margin does not move a target near a pillar.
  bool goal_is_target =
      field.distance(target, nullptr) >= target_threshold &&
      field.distance(window_.cell_center(goal_cell), nullptr) >= target_threshold;
  if (goal_is_target) {
    open_cell(goal_cell);  // evaluates the unknown flag
    touch(index_of(goal_cell)).state |= kOpen;
  } else {
    if (reaching_only) return std::nullopt;  // the path would end elsewhere
    // One in the start's sight, if there is one: across a thin wall the nearest open cell can be
    // the farthest to fly to, and which face of the wall is nearer can change with every replan
    // (corridor seed 124 shuttled between them for 35 s).
    const int radius = int(std::ceil(2 * clearances_.obstacle / res));
    if (auto moved = nearest_open_cell(goal_cell, radius, start)) goal_cell = *moved;
  }
  const Eigen::Vector3d goal_centre = window_.cell_center(goal_cell);
  const int64_t start_index = index_of(start_cell), goal_index = index_of(goal_cell);
  if (reaching_only && start_index != goal_index) {
    // No path costs less than the straight way between the cells' centres, less what summing
    // in float can lose (under 2^-23 of the sum per move, and a path has fewer moves than the
    // window has cells). A neighbour on the goal from then on would make the search fail only
    // after visiting every cell it can reach.
    const double straight = (window_.cell_center(start_cell) - goal_centre).norm();
    if (neighbour_holds(goal_centre, straight * (1 - 0x1p-23 * double(cells)))) return std::nullopt;
  }

  std::priority_queue<QueueEntry, std::vector<QueueEntry>, std::greater<>> queue;
  Node& source = touch(start_index);
  source.state = kEvaluated | kOpen;  // the drone is there: it can leave whatever the cell holds
  source.cost = 0;
  queue.push({0.0f, int32_t(start_index)});
  int64_t best_index = start_index;
  double best_remaining = (window_.cell_center(start_cell) - goal_centre).norm();
  bool reached = false;
  int expansions = 0;
  const bool bounded = std::isfinite(max_length_);
  // Cells are judged by their centres, up to half a cell diagonal from the polyline's vertices
  // (the start and the target lie off their cells' centres): the bound is widened by a diagonal
  // so that the target's cell always counts and a straight way within the bound is kept.
  const double bound = max_length_ + std::sqrt(3.0) * res;
  auto beyond = [&](Node& node, const Eigen::Vector3d& centre) {
    if (!(node.state & kMeasured)) {
      node.state |= kMeasured;
      if ((centre - start).norm() + (target - centre).norm() > bound) node.state |= kBeyond;
    }
    return bool(node.state & kBeyond);
  };
  while (!queue.empty()) {
    const QueueEntry top = queue.top();
    queue.pop();
    Node& node = touch(top.index);
    if (node.state & kClosed) continue;  // a stale duplicate entry
    node.state |= kClosed;
    if (top.index == goal_index) {
      reached = true;
      break;
    }
    if (++expansions > params_.max_expansions) break;
    const Eigen::Vector3i cell = cell_of(top.index);
    const double remaining = (window_.cell_center(cell) - goal_centre).norm();
    if (remaining < best_remaining) {
      best_remaining = remaining;
      best_index = top.index;
    }
    const float cost = node.cost;
    for (const Move& move : kMoves) {
      const Eigen::Vector3i next = cell + move.offset;
      if (!in_window(next)) continue;
      const int64_t index = index_of(next);
      Node& neighbour = touch(index);
      if (neighbour.state & kClosed) continue;  // a closed node is open and within the bound
      const Eigen::Vector3d centre = window_.cell_center(next);
      if ((bounded && beyond(neighbour, centre)) || !is_open(neighbour, centre)) continue;
      const double unknown = (neighbour.state & kUnknown) ? params_.unknown_cost : 0.0;
      const float next_cost = float(cost + res * move.cells * (1 + unknown));
      if (next_cost >= neighbour.cost) continue;
      if (neighbour_in_way(centre, next_cost)) continue;
      neighbour.cost = next_cost;
      neighbour.parent = top.index;
      const double heuristic = params_.heuristic_weight * (centre - goal_centre).norm();
      queue.push({float(next_cost + heuristic), int32_t(index)});
    }
  }

  if (reaching_only && !reached) return std::nullopt;
  const int64_t end_index = reached ? goal_index : best_index;
  if (end_index == start_index && start_index != goal_index) return std::nullopt;
  std::vector<Eigen::Vector3d> points;
  std::vector<double> costs;
  std::vector<bool> in_unknown;
  for (int64_t i = end_index; i != -1; i = nodes_[std::size_t(i)].parent) {
    const Node& node = nodes_[std::size_t(i)];
    points.push_back(window_.cell_center(cell_of(i)));
    costs.push_back(node.cost);
    in_unknown.push_back(node.state & kUnknown);
  }
  std::reverse(points.begin(), points.end());
  std::reverse(costs.begin(), costs.end());
  std::reverse(in_unknown.begin(), in_unknown.end());
  if (points.size() == 1) {  // the start's cell is the goal's
    points.push_back(points.front());
    costs.push_back(costs.front());
    in_unknown.push_back(in_unknown.front());
  }
  std::vector<double> unknown(points.size(), 0.0);  // as the search counted it: by the cell entered
  for (std::size_t i = 1; i < points.size(); ++i) {
    unknown[i] = unknown[i - 1] + (in_unknown[i] ? (points[i] - points[i - 1]).norm() : 0.0);
  }
  GuidePath path;
  path.reached_target = reached && goal_is_target;
  points.front() = start;
  if (path.reached_target) points.back() = target;
  path.points = shortcut(points, costs, unknown);
  return path;
}

}  // namespace mpcde::traj_optimizer
