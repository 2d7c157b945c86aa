#include "mpcde/yaw_planner/coverage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mpcde::yaw_planner {
namespace {

using local_map::CellState;
using local_map::LocalMap;

int positive_modulo(int a, int n) { return ((a % n) + n) % n; }

}  // namespace

ViewFan::ViewFan(const std::vector<int>& per_bin, int sector_bins)
    : bins_(int(per_bin.size())), sector_bins_(sector_bins), prefix_(2 * per_bin.size() + 1, 0) {
  for (int b = 0; b < 2 * bins_; ++b) prefix_[b + 1] = prefix_[b] + per_bin[b % bins_];
}

int ViewFan::sum(int first, int count) const {
  const int start = positive_modulo(first, bins_);
  return prefix_[start + count] - prefix_[start];
}

int ViewFan::sector(int centre) const { return sum(centre - sector_bins_ / 2, sector_bins_); }

int ViewFan::swept(int first_centre, int last_centre) const {
  // The turn in bins the short way round, in (-bins/2, bins/2].
  int turn = positive_modulo(last_centre - first_centre, bins_);
  if (turn > bins_ / 2) turn -= bins_;
  const int lowest_centre = std::min(first_centre, first_centre + turn);
  return sum(lowest_centre - sector_bins_ / 2, std::min(sector_bins_ + std::abs(turn), bins_));
}

CoverageEstimator::CoverageEstimator(double horizontal_fov_rad, CoverageParams params)
    : params_(params) {
  if (!(horizontal_fov_rad > 0) || !(params.range_m > 0) || params.rays_per_fov < 1) {
    throw std::invalid_argument("coverage: field of view, range and rays must be positive");
  }
  bins_ = std::max(1, int(std::lround(params.rays_per_fov * 2 * M_PI / horizontal_fov_rad)));
  sector_bins_ = std::min(params.rays_per_fov, bins_);
  bin_width_ = 2 * M_PI / bins_;
}

int CoverageEstimator::bin_of(double yaw) const {
  double a = std::fmod(yaw, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return std::min(int(a / bin_width_), bins_ - 1);
}

bool CoverageEstimator::in_sector(int bin, int centre) const {
  return positive_modulo(bin - (centre - sector_bins_ / 2), bins_) < sector_bins_;
}

void CoverageEstimator::record_view(int64_t utime, const Eigen::Vector3d& position, double yaw) {
  views_.push_back(View{utime, position, yaw});
  const int64_t window_us = int64_t(params_.window_s * 1e6);
  while (views_.front().utime < utime - window_us) views_.pop_front();
}

template <class Visit>
void CoverageEstimator::for_each_visible_cell(const LocalMap& map, const Eigen::Vector3d& observer,
                                              Visit&& visit) const {
  const Eigen::Vector3i centre = map.geometry().cell_of(observer);
  std::vector<double> shadow(bins_, std::numeric_limits<double>::infinity());
  for (const PolarCells::Cell& c : polar_.cells) {
    if (shadow[c.bin] < c.distance) continue;
    const Eigen::Vector3i cell = centre + Eigen::Vector3i(c.di, c.dj, 0);
    const CellState state = map.state(cell);
    visit(c, cell, state);
    if (state != CellState::kOccupied) continue;
    for (int s = 0; s < c.shadow_bins; ++s) {
      double& d = shadow[(c.shadow_first + s) % bins_];
      d = std::min(d, c.distance);
    }
  }
}

CoverageSnapshot CoverageEstimator::snapshot(const LocalMap& map) {
  const double resolution = map.geometry().resolution;
  if (polar_.resolution != resolution) {
    polar_.resolution = resolution;
    polar_.cells.clear();
    const int reach = int(std::ceil(params_.range_m / resolution));
    for (int dj = -reach; dj <= reach; ++dj) {
      for (int di = -reach; di <= reach; ++di) {
        const double distance = resolution * std::hypot(di, dj);
        if (distance == 0 || distance > params_.range_m) continue;
        const double direction = std::atan2(dj, di);
        // Half the angle the cell's diagonal subtends: no gaps between the shadows of a wall's
        // cells, whichever way the wall runs.
        const double half_width = std::atan2(resolution * M_SQRT1_2, distance);
        const int first = bin_of(direction - half_width);
        const int span = positive_modulo(bin_of(direction + half_width) - first, bins_) + 1;
        polar_.cells.push_back({di, dj, distance, bin_of(direction), first, span});
      }
    }
    std::stable_sort(polar_.cells.begin(), polar_.cells.end(),
                     [](const auto& a, const auto& b) { return a.distance < b.distance; });
  }
  CoverageSnapshot snapshot(*this, map);
  const local_map::GridGeometry& g = map.geometry();
  for (const View& view : views_) {
    const int centre = bin_of(view.yaw);
    for_each_visible_cell(map, view.position,
                          [&](const PolarCells::Cell& c, const Eigen::Vector3i& cell, CellState) {
                            if (!in_sector(c.bin, centre) || !g.contains(cell)) return;
                            snapshot.covered_[cell.x() + std::size_t(g.size.x()) * cell.y()] = 1;
                          });
  }
  return snapshot;
}

CoverageSnapshot::CoverageSnapshot(const CoverageEstimator& estimator, const LocalMap& map)
    : estimator_(estimator),
      map_(map),
      covered_(std::size_t(map.geometry().size.x()) * map.geometry().size.y(), 0) {}

double CoverageSnapshot::cells_per_bin() const {
  return double(estimator_.polar_.cells.size()) / estimator_.bins_;
}

ViewFan CoverageSnapshot::fan(const Eigen::Vector3d& observer) const {
  std::vector<int> per_bin(estimator_.bins_, 0);
  const local_map::GridGeometry& g = map_.geometry();
  estimator_.for_each_visible_cell(
      map_, observer, [&](const PolarCells::Cell& c, const Eigen::Vector3i& cell, CellState state) {
        // Beyond the map's window nothing can be told (nor kept): only its unknown cells count.
        if (state != CellState::kUnknown || !g.contains(cell)) return;
        if (covered_[cell.x() + std::size_t(g.size.x()) * cell.y()]) return;
        ++per_bin[c.bin];
      });
  return ViewFan(per_bin, estimator_.sector_bins_);
}

}  // namespace mpcde::yaw_planner
