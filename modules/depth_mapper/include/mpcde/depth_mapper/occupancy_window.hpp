// The mapper's robot-centred rolling window of log-odds occupancy, updated by ray casting.
#pragma once

#include "mpcde/local_map/grid.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <vector>

namespace mpcde::depth_mapper {

// Cells are centred on the lattice resolution * Z^3 (the world origin is a cell centre), so the
// floor z = 0 and a ceiling at a whole number of cells lie mid-layer, not on a cell boundary.
struct WindowShape {
  double resolution_m = 0.1;
  double xy_m = 10.0;         // m, side of the square window centred on the vehicle (whole cells)
  double lowest_z_m = 0.0;    // m, centre height of the lowest layer (rounded to the lattice)
  double highest_z_m = 3.0;   // m, centre height of the highest layer (rounded to the lattice)
};

// The inverse sensor model and the thresholds, as probabilities of occupancy.
struct OccupancyModel {
  double hit = 0.7;        // a cell holding a return
  double miss = 0.4;       // a cell a ray passed through
  double min = 0.12;       // clamping, so that a cell can change its mind quickly
  double max = 0.97;
  double occupied = 0.5;   // at or above: occupied
  double free = 0.3;       // at or below: free; in between (and never seen): unknown
};

class OccupancyWindow {
 public:
  // Throws std::invalid_argument on an empty or oversized window or an inconsistent model
  // (needs 0 < min < miss < 0.5 < hit < max < 1 and min <= free < occupied <= max).
  OccupancyWindow(const WindowShape& shape, const OccupancyModel& model);

  const local_map::GridGeometry& geometry() const { return geometry_; }

  // Scrolls (x and y only) so that P's cell is the window's middle one. Cells that stay inside
  // keep what they hold; the ones scrolled in are unknown.
  void centre_on(const Eigen::Vector3d& p);

  // One depth frame seen from ORIGIN. Each cell changes at most once per frame, a return wins
  // over a ray through the same cell, and a ray stops where it runs into cells that rays of the
  // frame already updated (near the camera they bundle):
  //   HITS: returns; their cells are hit and the cells on the way there missed;
  //   CLEARS: ends of rays that saw nothing within range; the cells on the way there and their
  //   own cells are missed, except cells already occupied, which no-return rays never erase
  //   (a surface too close for the sensor also gives no return).
  void integrate(const Eigen::Vector3d& origin, const std::vector<Eigen::Vector3f>& hits,
                 const std::vector<Eigen::Vector3f>& clears);

  local_map::CellState state(const Eigen::Vector3i& cell) const;  // kUnknown outside the window
  // Every cell, in GridGeometry order (kept up to date as cells change).
  const std::vector<local_map::CellState>& states() const { return states_; }

 private:
  // One cell's record, together so that a ray touches one cache line per cell.
  struct Cell {
    float log_odds;       // NaN: never observed
    uint32_t last_frame;  // the frame that last changed it
  };
  void mark(int64_t index, float log_odds_change);
  local_map::CellState classify(float log_odds) const;

  local_map::GridGeometry geometry_;
  Eigen::Vector2i min_cell_;  // lattice index of the window's cell (0, 0) in x and y
  float hit_, miss_, min_, max_, occupied_, free_;  // log-odds
  std::vector<Cell> cells_;
  std::vector<local_map::CellState> states_;  // classify() of each cell's log-odds
  uint32_t frame_ = 0;
};

}  // namespace mpcde::depth_mapper
