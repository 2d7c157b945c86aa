#include "mpcde/traj_optimizer/trajectory_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace mpcde::traj_optimizer {
namespace {

// One kind of violation over the samples: where it began and where it was worst.
struct Violation {
  const char* what;
  const char* relation;
  const char* unit;
  double first_t = std::numeric_limits<double>::infinity();
  double worst_excess = 0, worst_value = 0, worst_bound = 0, worst_t = 0;

  void add(double value, double bound, double t) {
    const double excess = relation[0] == '>' ? value - bound : bound - value;
    if (!(excess > 0)) return;  // NaN too, as the comparisons before did
    first_t = std::min(first_t, t);
    if (excess > worst_excess) {
      worst_excess = excess;
      worst_value = value;
      worst_bound = bound;
      worst_t = t;
    }
  }
  bool happened() const { return std::isfinite(first_t); }
  // The worst sample: a first crossing alone always reads as a hair over the bound. Value and
  // bound get as many decimals as it takes them to read apart (two at least, six at most).
  std::string describe() const {
    int decimals = 2;
    while (decimals < 6 && number(worst_value, decimals) == number(worst_bound, decimals)) ++decimals;
    char text[200];
    std::snprintf(text, sizeof text, "%s %s %s %s %s %s at t = %.2f s (from t = %.2f s)", what,
                  number(worst_value, decimals).c_str(), unit, relation, number(worst_bound, decimals).c_str(),
                  unit, worst_t, first_t);
    return text;
  }
  static std::string number(double v, int decimals) {
    char text[40];
    std::snprintf(text, sizeof text, "%.*f", decimals, v);
    return text;
  }
};

}  // namespace

CheckReport check_trajectory(const trajectory::PolynomialTrajectory& trajectory, double t_from,
                             const DistanceField* field,
                             const std::vector<PredictedNeighbour>& neighbours,
                             const CheckLimits& limits) {
  CheckReport report;
  t_from = std::clamp(t_from, 0.0, trajectory.duration());
  const double end = std::min(trajectory.duration(), t_from + limits.horizon);
  const trajectory::FlatState first = trajectory.at(t_from);
  double obstacle_required = 0;
  if (field) {
    const double start = field->distance(first.position, nullptr);
    obstacle_required =
        std::max(std::min(start, limits.obstacle_floor),
                 std::min(start, limits.clearances.obstacle) - limits.obstacle_slack);
  }
  std::vector<double> neighbour_required;
  for (const PredictedNeighbour& n : neighbours) {
    neighbour_required.push_back(std::min(
        n.clearance,
        ellipsoidal_distance(first.position, n.position_at(t_from, nullptr), limits.clearances.ellipsoid_c)));
  }

  Violation speed{"speed", ">", "m/s"}, acceleration{"acceleration", ">", "m/s^2"},
      obstacle{"obstacle distance", "<", "m"}, neighbour{"neighbour distance", "<", "m"};
  const int steps = std::max(1, int(std::ceil((end - t_from) / limits.step)));
  for (int i = 0; i <= steps; ++i) {
    const double t = t_from + (end - t_from) * double(i) / steps;
    const trajectory::FlatState s = trajectory.at(t);
    const double v = s.velocity.norm(), a = s.acceleration.norm();
    report.max_speed = std::max(report.max_speed, v);
    report.max_acceleration = std::max(report.max_acceleration, a);
    speed.add(v, limits.max_velocity, t);
    acceleration.add(a, limits.max_acceleration, t);
    if (field) {
      const double d = field->distance(s.position, nullptr);
      report.min_obstacle_distance = std::min(report.min_obstacle_distance, d);
      obstacle.add(d, obstacle_required, t);
    }
    for (std::size_t k = 0; k < neighbours.size(); ++k) {
      const double d = ellipsoidal_distance(s.position, neighbours[k].position_at(t, nullptr),
                                            limits.clearances.ellipsoid_c);
      report.min_swarm_distance = std::min(report.min_swarm_distance, d);
      neighbour.add(d, neighbour_required[k], t);
    }
  }
  report.dynamics_ok = !speed.happened() && !acceleration.happened();
  report.collision_free = !obstacle.happened() && !neighbour.happened();
  const Violation* earliest = nullptr;
  for (const Violation* kind : {&speed, &acceleration, &obstacle, &neighbour}) {
    if (kind->happened() && (!earliest || kind->first_t < earliest->first_t)) earliest = kind;
  }
  if (earliest) report.violation = earliest->describe();
  return report;
}

}  // namespace mpcde::traj_optimizer
