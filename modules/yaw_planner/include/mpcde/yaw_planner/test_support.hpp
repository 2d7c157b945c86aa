// For the tests and the benchmark: hand-built local maps, straight trajectories, track lists.
#pragma once

#include "mpcde/local_map/local_map.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace mpcde::yaw_planner::test_support {

using local_map::CellState;
using local_map::GridGeometry;
using local_map::LocalMap;

// A window of SIZE cells of RESOLUTION with its minimum corner at ORIGIN.
inline GridGeometry grid(const Eigen::Vector3d& origin, const Eigen::Vector3i& size,
                         double resolution = 0.1) {
  GridGeometry g;
  g.origin = origin;
  g.size = size;
  g.resolution = resolution;
  return g;
}

// The map whose cells hold STATE_AT(cell centre).
inline LocalMap map_of(const GridGeometry& g,
                       const std::function<CellState(const Eigen::Vector3d&)>& state_at,
                       double inflation_radius_m = 0.15) {
  std::vector<CellState> cells(g.cell_count());
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3i c(i, j, k);
        cells[g.index(c)] = state_at(g.centre_of(c));
      }
    }
  }
  return LocalMap(g, std::move(cells), inflation_radius_m);
}

// From P at constant velocity V for DURATION_S from START_UTIME: it ends in motion unless V = 0
// (a hover, which ends at rest).
inline trajectory::PolynomialTrajectory straight(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                                                 double duration_s, int64_t start_utime) {
  trajectory::PolynomialTrajectory::Coefficients c =
      trajectory::PolynomialTrajectory::Coefficients::Zero();
  c.col(0) = p;
  c.col(1) = v;
  return trajectory::PolynomialTrajectory(start_utime, {duration_s}, {c});
}

inline track_t track(int32_t id, int8_t status, const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                     int64_t last_seen_utime) {
  track_t t{};
  t.id = id;
  t.status = status;
  for (int a = 0; a < 3; ++a) {
    t.position[a] = p[a];
    t.velocity[a] = v[a];
  }
  for (int d = 0; d < 6; ++d) t.covariance[7 * d] = 0.01;
  t.last_seen_utime = last_seen_utime;
  t.hits = 10;
  return t;
}

inline track_list_t track_list(int64_t utime, std::vector<track_t> tracks) {
  track_list_t list{};
  list.utime = utime;
  list.num_tracks = int32_t(tracks.size());
  list.tracks = std::move(tracks);
  return list;
}

}  // namespace mpcde::yaw_planner::test_support
