#include "mpcde/yaw_planner/safety_margin.hpp"

#include "mpcde/runtime/messages.hpp"

#include <algorithm>
#include <limits>

namespace mpcde::yaw_planner {
namespace {

using local_map::CellState;
using local_map::GridGeometry;
using local_map::LocalMap;

// Below this speed (m/s) a trajectory's end is a hover.
constexpr double kRestSpeedMps = 0.01;

// Layer K of MAP with a one-cell ring round it (the unknown outside). UNKNOWN_BLOCKS: every cell
// that is not free, the ring included, becomes occupied; otherwise the cells keep their state.
LocalMap blocked_layer(const LocalMap& map, int k, bool unknown_blocks) {
  const GridGeometry& g = map.geometry();
  GridGeometry layer;
  layer.resolution = g.resolution;
  layer.origin = g.origin + Eigen::Vector3d(-g.resolution, -g.resolution, k * g.resolution);
  layer.size = Eigen::Vector3i(g.size.x() + 2, g.size.y() + 2, 1);
  const CellState blocked_unknown = unknown_blocks ? CellState::kOccupied : CellState::kUnknown;
  std::vector<CellState> cells(layer.cell_count(), blocked_unknown);
  for (int j = 0; j < g.size.y(); ++j) {
    for (int i = 0; i < g.size.x(); ++i) {
      const CellState state = map.state(Eigen::Vector3i(i, j, k));
      cells[layer.index(Eigen::Vector3i(i + 1, j + 1, 0))] =
          state == CellState::kUnknown ? blocked_unknown : state;
    }
  }
  return LocalMap(layer, std::move(cells), map.inflation_radius());
}

}  // namespace

FreeDistance::FreeDistance(const LocalMap& map, Clearance clearance)
    : map_(map), clearance_(clearance), layers_(std::size_t(map.geometry().size.z())) {}

FreeDistance::~FreeDistance() = default;

const LocalMap& FreeDistance::layer(int k) const {
  if (!layers_[k]) {
    layers_[k] = std::make_unique<LocalMap>(blocked_layer(map_, k, clearance_ == Clearance::kHorizontal));
  }
  return *layers_[k];
}

double FreeDistance::at(const Eigen::Vector3d& p) const {
  if (clearance_ == Clearance::kVolumetric) return map_.free_distance(p).distance;
  const int k = map_.geometry().cell_of(p).z();
  if (k < 0 || k >= map_.geometry().size.z()) return 0;
  return layer(k).obstacle_distance(p).distance;
}

SafetyProfile evaluate_safety(const LocalMap& map,
                              const trajectory::PolynomialTrajectory& trajectory, int64_t now_utime,
                              double speed_limit_mps, const SafetyParams& params) {
  SafetyProfile profile;
  profile.step_s = params.sample_step_s;
  const double elapsed = utime_to_seconds(now_utime - trajectory.start_utime());
  auto state = [&](double tau) { return trajectory.at(elapsed + tau); };
  const bool ends_at_rest = trajectory.at(trajectory.duration()).velocity.norm() < kRestSpeedMps;
  const double horizon =
      ends_at_rest ? params.max_safe_time_s
                   : std::clamp(trajectory.duration() - elapsed, 0.0, params.max_safe_time_s);

  // The confirmed stretch: samples 0..last, each segment between them free.
  std::vector<Eigen::Vector3d> points{state(0).position};
  double peak_speed = state(0).velocity.norm();
  if (map.segment_free(points.back(), points.back())) {
    for (int k = 1; k * params.sample_step_s <= horizon + 1e-9; ++k) {
      const trajectory::FlatState s = state(k * params.sample_step_s);
      if (!map.segment_free(points.back(), s.position)) break;
      points.push_back(s.position);
      peak_speed = std::max(peak_speed, s.velocity.norm());
    }
  }
  profile.safe_time_s = double(points.size() - 1) * params.sample_step_s;
  profile.safe_point = points.back();
  profile.speed_mps = std::max(speed_limit_mps, peak_speed);

  const FreeDistance free_distance(map, params.clearance);
  profile.decision_margin_s = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const double tau = double(k) * params.sample_step_s;
    const double margin =
        std::min(free_distance.at(points[k]) / profile.speed_mps, profile.safe_time_s - tau);
    profile.margins.push_back(margin);
    profile.decision_margin_s = std::min(profile.decision_margin_s, tau + margin);
  }
  return profile;
}

}  // namespace mpcde::yaw_planner
