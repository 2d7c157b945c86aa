// The dense check of a trajectory against the limits and clearances the optimiser only
// penalises softly: what decides whether a plan may be flown, and whether the trajectory being
// flown still holds against a newer map or newer predictions.
#pragma once

#include "mpcde/traj_optimizer/environment.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"

#include <limits>
#include <string>
#include <vector>

namespace mpcde::traj_optimizer {

struct CheckLimits {
  double max_velocity = std::numeric_limits<double>::infinity();      // m/s
  double max_acceleration = std::numeric_limits<double>::infinity();  // m/s^2
  // obstacle: the least ESDF value allowed (none by default); ellipsoid_c: the swarm metric
  // (margin: unused here).
  Clearances clearances{0, 0, Clearances{}.ellipsoid_c};
  // m: the trajectory may come this much nearer an obstacle than the clearance, or than the
  // start where the start is nearer (the penalty's optimum lands on the clearance, and the map's
  // grid makes even a move away dip by a hair), but the slack never takes it below
  // obstacle_floor (a start already nearer may get no nearer).
  double obstacle_slack = 0;
  double obstacle_floor = 0;  // m
  double step = 0.02;             // s, between checked samples
  // s after the first checked time beyond which nothing is checked (what lies farther is
  // replanned before it is reached); infinity: to the end.
  double horizon = std::numeric_limits<double>::infinity();
};

struct CheckReport {
  double max_speed = 0, max_acceleration = 0;
  double min_obstacle_distance = std::numeric_limits<double>::infinity();  // m
  double min_swarm_distance = std::numeric_limits<double>::infinity();     // m, ellipsoidal
  bool dynamics_ok = true;
  bool collision_free = true;
  // The kind of violation that begins first, at its worst sample ("" when none).
  std::string violation;
  bool ok() const { return dynamics_ok && collision_free; }
};

// Samples TRAJECTORY from local time T_FROM to its end (or LIMITS.horizon later), every
// LIMITS.step and at the last time.
// Neighbour times are the trajectory's local times. FIELD may be null (no obstacle check).
// Where a clearance is already short at T_FROM (the drone was pushed in, or a neighbour came
// close), the check requires only that it does not shrink further (by more than the obstacle
// slack, for obstacles; see CheckLimits).
CheckReport check_trajectory(const trajectory::PolynomialTrajectory& trajectory, double t_from,
                             const DistanceField* field,
                             const std::vector<PredictedNeighbour>& neighbours,
                             const CheckLimits& limits);

}  // namespace mpcde::traj_optimizer
