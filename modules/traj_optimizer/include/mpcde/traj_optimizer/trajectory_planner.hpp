// One replan (paper Sec. IV-C): guide path through the local map, MINCO seeded from it and
// optimised by L-BFGS on the cost of Eq. 15, a dense check of the result, a retry with heavier
// penalties when the check fails, and a stop when that fails too: straight braking, or an evasive
// stop to the side where a neighbour is predicted to come nearer. Never returns an optimised
// trajectory that failed the check.
#pragma once

#include "mpcde/traj_optimizer/environment.hpp"
#include "mpcde/traj_optimizer/guide_path.hpp"
#include "mpcde/traj_optimizer/lbfgs.hpp"
#include "mpcde/traj_optimizer/minco.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"
#include "mpcde/traj_optimizer/trajectory_check.hpp"
#include "mpcde/traj_optimizer/trajectory_cost.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace mpcde::traj_optimizer {

struct PlannerParams {
  Clearances clearances;            // kept by the front end, the cost and the check alike
  GuidePathParams guide;            // the front end's search
  double waypoint_spacing = 1.5;    // m, between MINCO waypoints on the guide path
  double time_margin = 1.3;         // initial durations: length / v_max times this
  CostWeights weights;
  int samples_per_piece = 8;
  LbfgsOptions solver;
  int retries = 2;                  // optimisations again, with heavier penalties, after a failed check
  double retry_weight_factor = 10;  // the failed terms' weights multiply by this with every retry
  double limit_tolerance = 0.05;    // the check allows speed and acceleration this much above limits
  double check_step = 0.02;         // s, between the check's samples
  // m: the check's obstacle slack and floor (CheckLimits); without the slack a drone before a
  // tight gap failed every plan by a millimetre and hovered for good.
  double obstacle_slack = 0.02;
  double obstacle_floor = 0.25;  // m: the 0.15 m frame plus one map cell
  // s: the check of a plan looks this far ahead only (0: the whole trajectory); what lies beyond
  // is replanned (every 0.5 s at least) before the drone gets there.
  double check_horizon = 3.0;
  // A last optimum that failed on speed or acceleration alone is flown with its durations
  // stretched, if by at most this factor, instead of stopping (1: never).
  double max_time_stretch = 2.0;
  // Evasive stops: rest points this far (m) and half as far to the side of the straight stop, in
  // evasion_directions horizontal directions; 0 disables them (always brake straight).
  double evasion_distance = 1.0;
  int evasion_directions = 8;
  double evasion_horizon = 2.0;  // s, a stop's neighbour distance is judged over this long
  double evasion_gain = 0.05;    // m, an evasive stop must keep neighbours this much farther
  // m: the front end and the cost see each neighbour through passing_on_the_right with this
  // offset, in full from a relative speed of the mission's speed limit; the check sees it as
  // predicted. 0: no passing rule (the paper's symmetric clearance).
  double passing_offset = 0.3;
  // m: the cost's comfort distance d_c (CostParams; its weight is weights.comfort). A neighbour
  // flown beside at little more than C_s sits where a camera looking ahead loses it (at 85 deg
  // of field of view, abreast is outside); a weak push away keeps room to see it again or to
  // react when it turns in. 0: none, the default: not measurably better on the suites
  // (docs/experiments.md 6.5); 1.5 m is the value measured.
  double comfort_distance = 0;
  // Only on a neighbour off the direction of flight: ahead, the camera sees, and crowds meet
  // there; room is kept where it cannot see.
  ComfortBearings comfort_bearings;
  // deg: a goal beyond the map is headed for this far to the right of its bearing (the local
  // target on that line), so that drones converging on one point wheel round it the same way
  // instead of meeting there; within the map the goal itself. 0: straight for the goal...
  double keep_right_deg = 20;
  // ...only where the guide path to that target reaches it within this times the straight
  // distance; else the local target on the goal's bearing (a wall or corridor in the way).
  double keep_right_detour = 1.3;
  // s, m: keep right yields to progress. Once the drone has gone this long without coming this
  // much nearer the goal (horizontally) than it has been, it heads along the goal's bearing until
  // the goal changes: a convention that stalls the flight (the turned target and the bearing
  // alternating among obstacles) is dropped rather than flown for ever.
  double keep_right_stall = 10;
  double keep_right_progress = 1.0;

  // The check's limits on clearances alone (no speed or acceleration): what a plan and the
  // trajectory being flown are both checked against.
  CheckLimits collision_limits() const;
};

struct PlanRequest {
  int64_t start_utime = 0;  // us, stamps the output; the planner's t = 0
  BoundaryState start;      // the state at t = 0
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double max_velocity = 1.0;      // m/s
  double max_acceleration = 2.0;  // m/s^2
  const DistanceField* map = nullptr;  // null: no map yet
  std::vector<PredictedNeighbour> neighbours;
};

enum class PlanOutcome {
  kOptimised,  // the first optimisation passed the check
  kRetried,    // a retry with heavier penalties passed it, or the last optimum slowed down
  kBraking,    // no plan: stopping along the current velocity
  kEvading,    // no plan: stopping to the side, away from a neighbour's predicted path
};

// True for the fallbacks, the outcomes that stop instead of flying on.
inline bool is_stop(PlanOutcome outcome) {
  return outcome == PlanOutcome::kBraking || outcome == PlanOutcome::kEvading;
}

struct PlanResult {
  PlanOutcome outcome = PlanOutcome::kBraking;
  // Why not kOptimised, and what the plan does instead of heading for the goal ("goal blocked in
  // the map: approaching the nearest free point"); "" for a plan optimised towards the goal.
  std::string reason;
  trajectory::PolynomialTrajectory trajectory;
  bool reaches_goal = false;  // ends at rest at the goal (else at a local target, or a stop)
  CheckReport check;          // of the optimised trajectory (empty when none was optimised)
  int iterations = 0;         // L-BFGS iterations, all attempts
  int evaluations = 0;        // cost evaluations, all attempts
};

const char* to_string(PlanOutcome outcome);

class TrajectoryPlanner {
 public:
  explicit TrajectoryPlanner(PlannerParams params);

  // Throws std::invalid_argument on a non-finite start or limits that are not positive and
  // finite; every other problem (non-finite goal, no map, no path, no feasible optimum) is a
  // stop (see stop()) with its reason. A goal nearer an obstacle in the map than the clearance
  // is approached (the plan ends at the nearest free point), with that as its reason.
  // Requests come in time order: plan() remembers the progress towards the goal
  // (keep_right_stall).
  PlanResult plan(const PlanRequest& request);

  // The stop for REQUEST with REASON: what plan() returns when it finds no plan, and what a
  // caller flies when it has no request worth planning (e.g. a stale map). Straight braking, or,
  // with a map and neighbours, the evasive stop that keeps the neighbours farthest when that
  // beats braking by evasion_gain, passes the check but for the neighbours and ends in seen
  // space. An evasive stop may still come within a neighbour's clearance: it is the better stop,
  // not a safe plan.
  PlanResult stop(const PlanRequest& request, std::string reason) const;

 private:
  struct InitialGuess {
    Eigen::Matrix3Xd inner_points;
    Eigen::VectorXd durations;
    Eigen::Vector3d end;
  };
  InitialGuess initial_guess(const GuidePath& path, const PlanRequest& request) const;
  CostParams cost_params(const PlanRequest& request, const CostWeights& weights) const;
  CheckLimits check_limits(const PlanRequest& request) const;
  PlanResult braking(const PlanRequest& request, std::string reason) const;
  // Over evasion_horizon from the stop's start (at rest after its end), the least ellipsoidal
  // distance to a neighbour less that neighbour's clearance (m; +inf without neighbours).
  double stop_neighbour_gap(const trajectory::PolynomialTrajectory& stop,
                            const std::vector<PredictedNeighbour>& neighbours) const;

  // Whether REQUEST's goal, beyond the map, is headed for right of its bearing: keep_right_deg
  // is on and the flight to this goal has not stalled. Updates progress_.
  bool keeps_right(const PlanRequest& request);

  // The progress towards the goal, for keep_right_stall.
  struct Progress {
    Eigen::Vector3d goal = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    double nearest = 0;         // m, the least horizontal distance to the goal so far
    int64_t nearest_utime = 0;  // us, when the drone came that near
    bool stalled = false;       // keep right dropped for this goal
  };

  PlannerParams params_;
  GuidePathSearch guide_;
  Progress progress_;
};

}  // namespace mpcde::traj_optimizer
