// The fallbacks when no safe plan was found: stop as soon as the acceleration limit allows, along
// the current velocity or displaced from it (an evasive stop), and stay there.
#pragma once

#include "mpcde/traj_optimizer/minco.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"

#include <cstdint>
#include <limits>

namespace mpcde::traj_optimizer {

// One quintic piece from START to rest (zero velocity and acceleration) whose acceleration stays
// within MAX_ACCELERATION (> 0) and speed within MAX_VELOCITY (or the start's, if higher), ending
// DISPLACEMENT (m) away from where a straight stop of the same duration would. At rest and with
// no displacement it is a hover in place.
trajectory::PolynomialTrajectory braking_trajectory(
    const BoundaryState& start, double max_acceleration, int64_t start_utime,
    const Eigen::Vector3d& displacement = Eigen::Vector3d::Zero(),
    double max_velocity = std::numeric_limits<double>::infinity());

}  // namespace mpcde::traj_optimizer
