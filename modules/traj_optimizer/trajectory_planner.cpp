#include "mpcde/traj_optimizer/trajectory_planner.hpp"

#include "mpcde/traj_optimizer/braking.hpp"

#include "mpcde/geometry/angles.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

namespace mpcde::traj_optimizer {
namespace {

// Where the straight line from START to GOAL leaves the window shrunk by MARGIN: the local
// target lies on the way to the goal, at the planning horizon, as EGO-Planner's and
// Fast-Planner's do. Projecting the goal onto the window axis by axis instead turned a goal far
// ahead and a little to the side into a target at the side within the first metres, so drones
// abreast with crossing goals converged at once (docs/decisions.md). A start outside the shrunk
// window (or a window thinner than twice the margin) falls back to that projection, which keeps
// the target inside.
Eigen::Vector3d local_target(const MapWindow& window, const Eigen::Vector3d& start,
                             const Eigen::Vector3d& goal, double margin) {
  const Eigen::Vector3d lo = window.origin.array() + margin, hi = window.max_corner().array() - margin;
  const bool start_inside = (lo.array() <= start.array()).all() && (start.array() <= hi.array()).all();
  if (start_inside) {
    // The exit parameter of the ray start + t (goal - start), t in [0, 1], from the box.
    const Eigen::Vector3d d = goal - start;
    double exit = 1.0;
    for (int axis = 0; axis < 3; ++axis) {
      if (d[axis] > 0) exit = std::min(exit, (hi[axis] - start[axis]) / d[axis]);
      if (d[axis] < 0) exit = std::min(exit, (lo[axis] - start[axis]) / d[axis]);
    }
    return start + std::max(0.0, exit) * d;
  }
  Eigen::Vector3d target;
  for (int axis = 0; axis < 3; ++axis) {
    target[axis] = lo[axis] <= hi[axis] ? std::clamp(goal[axis], lo[axis], hi[axis])
                                        : 0.5 * (window.origin[axis] + window.max_corner()[axis]);
  }
  return target;
}

// GOAL turned ANGLE (rad) clockwise about START, horizontally: the bearing the drone heads for.
Eigen::Vector3d keep_right(const Eigen::Vector3d& start, const Eigen::Vector3d& goal, double angle) {
  return start + Eigen::AngleAxisd(-angle, Eigen::Vector3d::UnitZ()) * (goal - start);
}

double length(const std::vector<Eigen::Vector3d>& points) {
  double sum = 0;
  for (std::size_t i = 1; i < points.size(); ++i) sum += (points[i] - points[i - 1]).norm();
  return sum;
}

bool positive_finite(double x) { return std::isfinite(x) && x > 0; }

}  // namespace

CheckLimits PlannerParams::collision_limits() const {
  CheckLimits limits;
  limits.clearances = clearances;
  limits.obstacle_slack = obstacle_slack;
  limits.obstacle_floor = obstacle_floor;
  limits.step = check_step;
  if (check_horizon > 0) limits.horizon = check_horizon;
  return limits;
}

const char* to_string(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kOptimised: return "optimised";
    case PlanOutcome::kRetried: return "optimised after a retry";
    case PlanOutcome::kBraking: return "braking";
    case PlanOutcome::kEvading: return "evading";
  }
  return "?";
}

TrajectoryPlanner::TrajectoryPlanner(PlannerParams params)
    : params_(params),
      guide_(params.clearances, params.guide) {
  if (!(params.comfort_bearings.from_deg < params.comfort_bearings.to_deg)) {
    throw std::invalid_argument("TrajectoryPlanner: comfort_from_deg must be less than comfort_to_deg");
  }
}

CostParams TrajectoryPlanner::cost_params(const PlanRequest& request,
                                          const CostWeights& weights) const {
  CostParams p;
  p.weights = weights;
  p.max_velocity = request.max_velocity;
  p.max_acceleration = request.max_acceleration;
  p.clearances = params_.clearances;
  p.comfort_distance = params_.comfort_distance;
  p.comfort_bearings = params_.comfort_bearings;
  p.samples_per_piece = params_.samples_per_piece;
  return p;
}

CheckLimits TrajectoryPlanner::check_limits(const PlanRequest& request) const {
  CheckLimits limits = params_.collision_limits();
  limits.max_velocity = request.max_velocity * (1 + params_.limit_tolerance);
  limits.max_acceleration = request.max_acceleration * (1 + params_.limit_tolerance);
  return limits;
}

TrajectoryPlanner::InitialGuess TrajectoryPlanner::initial_guess(const GuidePath& path,
                                                                 const PlanRequest& request) const {
  // Waypoints at equal arc length along the guide, no farther apart than the spacing: a winding
  // guide does not turn into many short, stiff pieces (the obstacle term keeps the corners).
  // Durations at a cruise of v_max / time_margin, plus half the time to reach it at either end.
  std::vector<double> arc{0.0};
  for (std::size_t i = 1; i < path.points.size(); ++i) {
    arc.push_back(arc.back() + (path.points[i] - path.points[i - 1]).norm());
  }
  const double length = arc.back();
  const int pieces = std::max(1, int(std::ceil(length / params_.waypoint_spacing)));
  auto point_at = [&](double s) {
    const std::size_t i = std::min<std::size_t>(
        std::upper_bound(arc.begin(), arc.end(), s) - arc.begin(), arc.size() - 1);
    const double span = arc[i] - arc[i - 1];
    const double f = span > 0 ? (s - arc[i - 1]) / span : 1.0;
    return Eigen::Vector3d(path.points[i - 1] + f * (path.points[i] - path.points[i - 1]));
  };
  const double cruise = request.max_velocity / params_.time_margin;
  const double ramp = 0.5 * cruise / request.max_acceleration;
  InitialGuess guess;
  guess.inner_points.resize(3, pieces - 1);
  guess.durations.resize(pieces);
  for (int k = 0; k < pieces; ++k) {
    if (k + 1 < pieces) guess.inner_points.col(k) = point_at(length * (k + 1) / pieces);
    guess.durations(k) = length / pieces / cruise + (k == 0 ? ramp : 0) + (k + 1 == pieces ? ramp : 0);
  }
  guess.end = path.points.back();
  return guess;
}

PlanResult TrajectoryPlanner::braking(const PlanRequest& request, std::string reason) const {
  PlanResult result;
  result.outcome = PlanOutcome::kBraking;
  result.reason = std::move(reason);
  result.trajectory =
      braking_trajectory(request.start, request.max_acceleration, request.start_utime);
  return result;
}

double TrajectoryPlanner::stop_neighbour_gap(const trajectory::PolynomialTrajectory& stop,
                                             const std::vector<PredictedNeighbour>& neighbours) const {
  double gap = std::numeric_limits<double>::infinity();
  const int steps = std::max(1, int(std::ceil(params_.evasion_horizon / params_.check_step)));
  for (int i = 0; i <= steps; ++i) {
    const double t = params_.evasion_horizon * i / steps;
    const Eigen::Vector3d p = stop.at(std::min(t, stop.duration())).position;
    for (const PredictedNeighbour& n : neighbours) {
      gap = std::min(gap, ellipsoidal_distance(p, n.position_at(t, nullptr), params_.clearances.ellipsoid_c) -
                              n.clearance);
    }
  }
  return gap;
}

PlanResult TrajectoryPlanner::stop(const PlanRequest& request, std::string reason) const {
  PlanResult best = braking(request, reason);
  if (request.neighbours.empty() || !(params_.evasion_distance > 0) || !request.map) return best;
  const DistanceField& map = *request.map;
  const double braking_gap = stop_neighbour_gap(best.trajectory, request.neighbours);
  double best_gap = braking_gap + params_.evasion_gain;
  // An evasive stop must pass the check but for the neighbours (judged by the gap instead): the
  // mission's limits, the obstacle clearance (or no nearer than now, if nearer); and it may not
  // end in space the map has not seen.
  const CheckLimits limits = check_limits(request);
  for (const double reach : {0.5 * params_.evasion_distance, params_.evasion_distance}) {
    for (int k = 0; k < params_.evasion_directions; ++k) {
      const double angle = 2 * M_PI * k / params_.evasion_directions;
      const Eigen::Vector3d displacement(reach * std::cos(angle), reach * std::sin(angle), 0);
      trajectory::PolynomialTrajectory candidate =
          braking_trajectory(request.start, request.max_acceleration, request.start_utime,
                             displacement, request.max_velocity);
      const double gap = stop_neighbour_gap(candidate, request.neighbours);
      if (gap <= best_gap) continue;
      if (map.is_unknown(candidate.at(candidate.duration()).position)) continue;
      if (!check_trajectory(candidate, 0, &map, {}, limits).ok()) continue;
      best_gap = gap;
      best.outcome = PlanOutcome::kEvading;
      best.trajectory = std::move(candidate);
    }
  }
  // No figures in the reason: the module warns once per change of it, not at every replan.
  if (best.outcome == PlanOutcome::kEvading) best.reason += "; stepping aside from a neighbour";
  return best;
}

bool TrajectoryPlanner::keeps_right(const PlanRequest& request) {
  const double distance = (request.goal - request.start.position).head<2>().norm();
  if (request.goal != progress_.goal || request.start_utime < progress_.nearest_utime) {
    progress_ = {request.goal, distance, request.start_utime, false};
  } else if (distance <= progress_.nearest - params_.keep_right_progress) {
    progress_.nearest = distance;
    progress_.nearest_utime = request.start_utime;
  } else if (double(request.start_utime) - double(progress_.nearest_utime) >  // no overflow
             params_.keep_right_stall * 1e6) {
    progress_.stalled = true;
  }
  return params_.keep_right_deg > 0 && !progress_.stalled;
}

PlanResult TrajectoryPlanner::plan(const PlanRequest& request) {
  const BoundaryState& start = request.start;
  if (!start.position.allFinite() || !start.velocity.allFinite() ||
      !start.acceleration.allFinite()) {
    throw std::invalid_argument("TrajectoryPlanner: non-finite start state");
  }
  if (!positive_finite(request.max_velocity) || !positive_finite(request.max_acceleration)) {
    throw std::invalid_argument("TrajectoryPlanner: limits must be positive and finite");
  }
  if (!request.goal.allFinite()) return stop(request, "non-finite goal");
  if (!request.map) return stop(request, "no local map");
  const DistanceField& map = *request.map;
  const MapWindow window = map.window();
  const bool goal_in_window = window.contains(request.goal);
  // A goal the map holds blocked is approached, not given up: the map may be wrong there (a
  // neighbour that passed it is mapped until the camera sees the place free again), and only
  // nearer can the camera see it. The guide path ends at the nearest open cell it reaches.
  const bool goal_blocked =
      goal_in_window && map.distance(request.goal, nullptr) < params_.clearances.obstacle;
  const auto noted = [goal_blocked](PlanResult& r) {
    static const std::string kApproach = "goal blocked in the map: approaching the nearest free point";
    if (goal_blocked) r.reason = r.reason.empty() ? kApproach : kApproach + "; " + r.reason;
    return std::move(r);
  };
  // What the front end and the cost keep clear of; the check keeps the predictions' clearances.
  std::vector<PredictedNeighbour> passed;
  passed.reserve(request.neighbours.size());
  for (const PredictedNeighbour& n : request.neighbours) {
    passed.push_back(passing_on_the_right(n, start.velocity, params_.passing_offset,
                                          request.max_velocity));
  }
  const double speed = request.max_velocity / params_.time_margin;
  const auto search_to = [&](const Eigen::Vector3d& target, double max_length) {
    return guide_.search(map, start.position, target, passed, speed, max_length);
  };
  constexpr double kAnyLength = std::numeric_limits<double>::infinity();
  const double target_margin = params_.clearances.obstacle + window.resolution;
  std::optional<GuidePath> path;
  if (goal_in_window) {
    path = search_to(request.goal, kAnyLength);
  } else {
    // Right of the goal's bearing where that way is open and nearly straight; else (a wall, a
    // corridor heading elsewhere) the goal's bearing itself.
    if (keeps_right(request)) {
      const Eigen::Vector3d right = local_target(
          window, start.position,
          keep_right(start.position, request.goal, params_.keep_right_deg * geometry::kDegree), target_margin);
      const double max_length = params_.keep_right_detour * (right - start.position).norm();
      path = search_to(right, max_length);
      if (path && length(path->points) > max_length) {  // a bounded search reaches or fails
        path.reset();
      }
    }
    if (!path) {
      const Eigen::Vector3d target =
          local_target(window, start.position, request.goal, target_margin);
      path = search_to(target, kAnyLength);
    }
  }
  if (!path) {
    return stop(request, "no guide path: the start is outside the map, in an obstacle or enclosed");
  }

  const InitialGuess guess = initial_guess(*path, request);
  const int pieces = int(guess.durations.size());
  BoundaryState tail;
  tail.position = guess.end;
  PlanResult result;
  // A blocked goal is not reached by a plan that ends short of it: replans go on, and the map
  // may show the goal free on the way.
  result.reaches_goal = goal_in_window && path->reached_target && !goal_blocked;
  Eigen::VectorXd x;
  Eigen::Matrix3Xd inner_points;
  Eigen::VectorXd durations;
  CostWeights weights = params_.weights;
  for (int attempt = 0; attempt <= params_.retries; ++attempt) {
    TrajectoryCost cost(start, tail, pieces, map, passed, cost_params(request, weights));
    // A retry starts where the last attempt ended: near feasible, it needs few iterations.
    if (attempt == 0 || !x.allFinite()) x = cost.pack(guess.inner_points, guess.durations);
    const LbfgsReport solve = minimise_lbfgs(
        [&cost](const double* v, double* g) { return cost.evaluate(v, g); }, x, params_.solver);
    result.iterations += solve.iterations;
    result.evaluations += solve.evaluations;
    cost.evaluate(x.data(), nullptr);
    cost.unpack(x.data(), inner_points, durations);
    trajectory::PolynomialTrajectory candidate = cost.minco().to_trajectory(request.start_utime);
    result.check = check_trajectory(candidate, 0, &map, request.neighbours, check_limits(request));
    if (result.check.ok()) {
      result.outcome = attempt == 0 ? PlanOutcome::kOptimised : PlanOutcome::kRetried;
      result.trajectory = std::move(candidate);
      return noted(result);
    }
    result.reason = (attempt == 0 ? "first optimum failed the check: " : "retry failed the check: ") +
                    result.check.violation;
    // Heavier penalties on what failed: the balance with the other penalties is what moves.
    if (!result.check.dynamics_ok) {
      weights.velocity *= params_.retry_weight_factor;
      weights.acceleration *= params_.retry_weight_factor;
    }
    if (!result.check.collision_free) {
      weights.obstacle *= params_.retry_weight_factor;
      weights.swarm *= params_.retry_weight_factor;
    }
  }
  // Failed on speed or acceleration alone: typically a peak between the penalty's samples, by a
  // few per cent, which heavier weights do not move; in a tight forest, by up to a quarter. The same waypoints, slower, rather than a stop
  // (a drone at rest replans from rest and can fail the same way again, for good).
  if (result.check.collision_free && !result.check.dynamics_ok && durations.allFinite()) {
    const double stretch = 1.01 * std::max({1.0, result.check.max_speed / request.max_velocity,
                                            std::sqrt(result.check.max_acceleration /
                                                      request.max_acceleration)});
    if (stretch <= params_.max_time_stretch) {
      Minco minco;
      minco.set_boundary(start, tail, pieces);
      minco.generate(inner_points, durations * stretch);
      trajectory::PolynomialTrajectory slower = minco.to_trajectory(request.start_utime);
      const CheckReport check =
          check_trajectory(slower, 0, &map, request.neighbours, check_limits(request));
      if (check.ok()) {
        result.outcome = PlanOutcome::kRetried;
        result.reason += "; flown slower (durations stretched)";
        result.check = check;
        result.trajectory = std::move(slower);
        return noted(result);
      }
    }
  }
  PlanResult failed = stop(request, "no feasible trajectory (" + result.reason + ")");
  failed.check = result.check;
  failed.iterations = result.iterations;
  failed.evaluations = result.evaluations;
  return noted(failed);
}

}  // namespace mpcde::traj_optimizer
