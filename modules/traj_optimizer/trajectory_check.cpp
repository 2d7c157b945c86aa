#include "trajectory_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace mpcde::traj_optimizer {
namespace {

std::string describe(const char* what, double value, const char* relation, double bound,
                     const char* unit, double t) {
  char text[160];
  std::snprintf(text, sizeof text, "%s %.2f %s %s %.2f %s at t = %.2f s", what, value, unit,
                relation, bound, unit, t);
  return text;
}

}  // namespace

CheckReport check_trajectory(const trajectory::PolynomialTrajectory& trajectory, double t_from,
                             const DistanceField* field,
                             const std::vector<PredictedNeighbour>& neighbours,
                             const CheckLimits& limits) {
  CheckReport report;
  auto fail = [&](bool& flag, std::string what) {
    flag = false;
    if (report.violation.empty()) report.violation = std::move(what);
  };
  t_from = std::clamp(t_from, 0.0, trajectory.duration());
  const double end = std::min(trajectory.duration(), t_from + limits.horizon);
  const trajectory::FlatState first = trajectory.at(t_from);
  double obstacle_required = 0;
  if (field) {
    const double start = field->distance(first.position, nullptr);
    obstacle_required =
        std::max(std::min(start, limits.obstacle_floor),
                 std::min(start, limits.obstacle_clearance) - limits.obstacle_slack);
  }
  std::vector<double> neighbour_required;
  for (const PredictedNeighbour& n : neighbours) {
    neighbour_required.push_back(std::min(
        n.clearance,
        ellipsoidal_distance(first.position, n.position_at(t_from, nullptr), limits.ellipsoid_c)));
  }

  const int steps = std::max(1, int(std::ceil((end - t_from) / limits.step)));
  for (int i = 0; i <= steps; ++i) {
    const double t = t_from + (end - t_from) * double(i) / steps;
    const trajectory::FlatState s = trajectory.at(t);
    const double speed = s.velocity.norm(), accel = s.acceleration.norm();
    report.max_speed = std::max(report.max_speed, speed);
    report.max_acceleration = std::max(report.max_acceleration, accel);
    if (speed > limits.max_velocity) {
      fail(report.dynamics_ok, describe("speed", speed, ">", limits.max_velocity, "m/s", t));
    }
    if (accel > limits.max_acceleration) {
      fail(report.dynamics_ok,
           describe("acceleration", accel, ">", limits.max_acceleration, "m/s^2", t));
    }
    if (field) {
      const double d = field->distance(s.position, nullptr);
      report.min_obstacle_distance = std::min(report.min_obstacle_distance, d);
      if (d < obstacle_required) {
        fail(report.collision_free, describe("obstacle distance", d, "<", obstacle_required, "m", t));
      }
    }
    for (std::size_t k = 0; k < neighbours.size(); ++k) {
      const double d = ellipsoidal_distance(s.position, neighbours[k].position_at(t, nullptr),
                                            limits.ellipsoid_c);
      report.min_swarm_distance = std::min(report.min_swarm_distance, d);
      if (d < neighbour_required[k]) {
        fail(report.collision_free, describe("neighbour distance", d, "<", neighbour_required[k], "m", t));
      }
    }
  }
  return report;
}

}  // namespace mpcde::traj_optimizer
