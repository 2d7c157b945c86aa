// The safety margin of paper Eq. 1 along the trajectory being flown: the safe point P_s (the
// furthest point reached through confirmed free space from now on), the safe time tau_s and
// S(tau) = min(d_free(P(tau)) / v_max, tau_s - tau).
#pragma once

#include "mpcde/local_map/local_map.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace mpcde::yaw_planner {

// How d_free is measured.
enum class Clearance {
  // The paper's Eq. 1 as written: the ESDF, the distance to the nearest occupied cell in the
  // horizontal layer of cells holding the point; unknown space ahead is guarded by tau_s alone.
  kHorizontalObstacles,
  // The rest follow paper reading R8: to the nearest cell that is occupied or unknown.
  // In the horizontal layer of cells holding the point: the floor and ceiling, which the swarm
  // never flies towards, do not count (in 3-D they cap d_free near 1 m at a flight height of
  // 1.2 m, hence S below tau_t for good at 1 m/s).
  kHorizontal,
  // LocalMap::free_distance as it is: in 3-D, everything outside the grid unknown.
  kVolumetric,
};

// d_free on one map: the distance (m, inflation radius subtracted) from a point to the nearest
// cell that is occupied (kHorizontalObstacles) or occupied or unknown (the others).
class FreeDistance {
 public:
  // MAP must outlive this object.
  FreeDistance(const local_map::LocalMap& map, Clearance clearance);
  ~FreeDistance();

  // Horizontal: 0 at heights outside the grid, where everything is unknown.
  double at(const Eigen::Vector3d& p) const;

 private:
  const local_map::LocalMap& layer(int k) const;

  const local_map::LocalMap& map_;
  Clearance clearance_;
  // Horizontal layers as one-cell-thick maps (with a ring of cells round the grid, the unknown
  // outside) whose obstacle distance is the layer's d_free: for kHorizontal every cell that is
  // not free is occupied there. Built on the first query of each layer.
  mutable std::vector<std::unique_ptr<local_map::LocalMap>> layers_;
};

struct SafetyParams {
  Clearance clearance = Clearance::kHorizontal;
  double sample_step_s = 0.05;   // s, spacing of the samples of P(tau)
  double max_safe_time_s = 5.0;  // s, tau_s is looked for up to this far ahead
};

struct SafetyProfile {
  double step_s = 0.05;         // s, spacing of the margins
  std::vector<double> margins;  // s, S(k step) for k step in [0, tau_s]; S(0) first
  double safe_time_s = 0;       // tau_s
  double speed_mps = 0;         // the v_max of Eq. 1 that was used
  Eigen::Vector3d safe_point = Eigen::Vector3d::Zero();  // P_s, in W
  // min over tau in [0, tau_s] of tau + S(tau): the earliest time from now at which the drone,
  // at P(tau) on its way, could reach space not confirmed free. It is at most S(0) and is what
  // the mode switch compares with tau_t: the time the camera has to turn back.
  double decision_margin_s = 0;

  double margin_now_s() const { return margins.empty() ? 0.0 : margins.front(); }
};

// The profile along TRAJECTORY from NOW_UTIME on MAP. A segment between consecutive samples is
// confirmed when LocalMap::segment_free holds for it (every cell crossed free, the inflated
// vehicle fits). Past the trajectory's end the drone stays at its end point if the trajectory
// ends at rest; a trajectory that ends in motion is confirmed only up to its end.
// SPEED_LIMIT_MPS (> 0) is v_max of Eq. 1, the mission's speed limit; the trajectory's own peak
// speed on the confirmed stretch is used where it is higher.
SafetyProfile evaluate_safety(const local_map::LocalMap& map,
                              const trajectory::PolynomialTrajectory& trajectory, int64_t now_utime,
                              double speed_limit_mps, const SafetyParams& params);

}  // namespace mpcde::yaw_planner
