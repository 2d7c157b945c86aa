// The exploring mode's lightweight coverage estimator (paper Eq. 3, paper reading R11), in the
// horizontal layer of cells at the observer's height (the observed area S_obs is floor area).
//
// Round an observer the plane is cut into angular bins, rays_per_fov of them per horizontal field
// of view (the paper's 72 rays per sector). Walking the cells within range in order of distance,
// each occupied cell shadows the bins it spans, so a bin holds the cells its ray sees up to the
// first obstacle. A cell is new when it is unknown in the map and no view of the recent window
// (the executed yaws of the last window_s) covered it: the map has not confirmed it yet although
// the camera looked, or it stays unknown (beyond the mapper's clearing range). A candidate yaw's
// sector is a run of bins, so its new area, and what it adds to the sector of the previous yaw,
// are prefix-sum differences: every candidate yaw of a lattice layer shares one pass over the
// cells. (The lattice's use of it, Eq. 3 with this union, is in yaw_planner.cpp.)
#pragma once

#include "mpcde/local_map/local_map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <deque>
#include <vector>

namespace mpcde::yaw_planner {

struct CoverageParams {
  double range_m = 4.5;   // m, how far a view confirms free space (the mapper's no_return_clear_m)
  int rays_per_fov = 72;  // angular bins per horizontal field of view
  double window_s = 1.0;  // s, executed views this recent count as covered (Eq. 3's window W)
};

// The cells within range of an observer's cell, nearest first, with their bins.
struct PolarCells {
  struct Cell {
    int di, dj;                     // offset from the observer's cell
    double distance;                // m, between cell centres
    int bin;                        // of the direction to its centre
    int shadow_first, shadow_bins;  // the bins it hides when occupied
  };
  double resolution = 0;
  std::vector<Cell> cells;
};

// Per bin round one observer, the new cells a view from there sees.
class ViewFan {
 public:
  ViewFan(const std::vector<int>& per_bin, int sector_bins);

  // The new cells of the sector centred on bin CENTRE.
  int sector(int centre) const;
  // The new cells of the union of the sectors centred on every bin from FIRST to LAST the short
  // way round: what a sweep from FIRST to LAST sees.
  int swept(int first_centre, int last_centre) const;

 private:
  int sum(int first, int count) const;

  int bins_, sector_bins_;
  std::vector<int> prefix_;  // over the bins twice round, so that sums may wrap
};

class CoverageEstimator;

// The coverage picture of one planning cycle: one map with the recent views rasterised on it.
// It refers to the map and the estimator, which must outlive it.
class CoverageSnapshot {
 public:
  ViewFan fan(const Eigen::Vector3d& observer) const;
  // A full fan's new cells per bin when everything in range is new and nothing occludes: the
  // scale on which the exploring reward is normalised.
  double cells_per_bin() const;

 private:
  friend class CoverageEstimator;
  CoverageSnapshot(const CoverageEstimator& estimator, const local_map::LocalMap& map);

  const CoverageEstimator& estimator_;
  const local_map::LocalMap& map_;
  std::vector<uint8_t> covered_;  // per (i, j) of the map's grid
};

class CoverageEstimator {
 public:
  // Throws std::invalid_argument on a non-positive field of view, range or ray count.
  CoverageEstimator(double horizontal_fov_rad, CoverageParams params);

  int bins() const { return bins_; }
  int sector_bins() const { return sector_bins_; }
  int bin_of(double yaw) const;

  // The camera looked along YAW from POSITION at UTIME (an executed view of the window); views
  // older than the window before UTIME are forgotten.
  void record_view(int64_t utime, const Eigen::Vector3d& position, double yaw);
  // The picture on MAP with the views of the window.
  CoverageSnapshot snapshot(const local_map::LocalMap& map);

 private:
  friend class CoverageSnapshot;
  struct View {
    int64_t utime;
    Eigen::Vector3d position;
    double yaw;
  };
  // Calls visit(cell, grid cell, state) for every cell of the polar table, seen from OBSERVER on
  // MAP, that no occupied cell nearer to it hides.
  template <class Visit>
  void for_each_visible_cell(const local_map::LocalMap& map, const Eigen::Vector3d& observer,
                             Visit&& visit) const;
  bool in_sector(int bin, int centre) const;

  CoverageParams params_;
  int bins_, sector_bins_;
  double bin_width_;
  PolarCells polar_;  // for the resolution of the newest map
  std::deque<View> views_;
};

}  // namespace mpcde::yaw_planner
