#include "mpcde/traj_optimizer/traj_optimizer_module.hpp"

#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/messages.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace mpcde::traj_optimizer {
namespace {

Eigen::Vector3d vector_of(const double* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

bool same_point(const double* a, const double* b) { return (vector_of(a) - vector_of(b)).norm() < 1e-6; }

bool same_mission(const mission_v3_t& a, const mission_v3_t& b) {
  return same_point(a.goal, b.goal) && a.max_velocity_mps == b.max_velocity_mps &&
         a.max_acceleration_mps2 == b.max_acceleration_mps2 && a.swarm_clearance_m == b.swarm_clearance_m &&
         a.has_geofence == b.has_geofence &&
         (!a.has_geofence || (same_point(a.geofence_min, b.geofence_min) &&
                              same_point(a.geofence_max, b.geofence_max)));
}

// A broadcast trajectory as a neighbour: held at its ends, like the tracker's prediction.
PredictedNeighbour shared_neighbour(const trajectory::PolynomialTrajectory& trajectory,
                                    int64_t reference_utime, double clearance) {
  PredictedNeighbour neighbour;
  neighbour.clearance = clearance;
  const double offset = utime_to_seconds(reference_utime - trajectory.start_utime());
  neighbour.position_at = [trajectory, offset](double t, Eigen::Vector3d* velocity) {
    const double local = t + offset;
    const trajectory::FlatState s = trajectory.at(local);
    if (velocity) {
      *velocity = local > 0 && local < trajectory.duration() ? s.velocity : Eigen::Vector3d::Zero();
    }
    return s.position;
  };
  return neighbour;
}

}  // namespace

void Params::declare(ParamSet& p) {
  PlannerParams& o = planner;
  p.add("neighbour_source", neighbour_source, {"tracker", "shared"},
        "tracker: TRACKS (communication denied); shared: SWARM_TRAJECTORY_IN/OUT (baselines)")
      .add("max_shared_senders", max_shared_senders, "", 1, 1000,
           "shared: trajectories of at most this many senders are kept; one from a further "
           "sender is rejected (a flood of sender ids cannot grow memory)")
      .add("replan_period_s", replan_period_s, "s", 0.05, 10,
           "periodic replanning while the trajectory does not end at the goal")
      .add("start_lead_s", start_lead_s, "s", 0, 1,
           "a new trajectory starts this long after the module time it is planned at")
      .add("max_tracking_error_m", max_tracking_error_m, "m", 0.01, 10,
           "odometry farther off the trajectory: plan from odometry instead")
      .add("map_timeout_s", map_timeout_s, "s", 0.05, 10, "an older local map is not planned with: brake")
      .add("prediction_horizon_s", prediction_horizon_s, "s", 0.05, 10,
           "neighbour predictions are held beyond this (paper reading R7)")
      .add("unseen_clearance_factor", unseen_clearance_factor, "", 1, 5,
           "clearance factor for tracks unseen for t_hold (paper reading R13)")
      .add("brake_deceleration_mps2", brake_deceleration_mps2, "m/s^2", 0.1, 20,
           "braking deceleration before any valid mission gave a_max")
      .add("obstacle_clearance_m", o.clearances.obstacle, "m", 0, 5,
           "least distance from the drone's centre to an occupied cell")
      .add("clearance_margin_m", o.clearances.margin, "m", 0, 2,
           "obstacle and swarm penalties act this far outside the clearances")
      .add("ellipsoid_c", o.clearances.ellipsoid_c, "", 1, 100, "swarm metric E = diag(1, 1, 1/c) (paper reading R12)")
      .add("gap_margin_m", o.guide.gap_margin, "m", 0, 1,
           "front end: keeps this much more than the clearance from obstacles first, and passes "
           "narrower gaps only when that finds no path to the target")
      .add("unknown_cost", o.guide.unknown_cost, "", 0, 100,
           "front end: extra cost per metre through unknown space")
      .add("heuristic_weight", o.guide.heuristic_weight, "", 1, 10, "front end: A* heuristic inflation")
      .add("max_expansions", o.guide.max_expansions, "nodes", 100, 100000000,
           "front end: A* budget, per search")
      .add("waypoint_spacing_m", o.waypoint_spacing, "m", 0.2, 10,
           "MINCO waypoints along the guide path at most this far apart")
      .add("time_margin", o.time_margin, "", 1, 5, "initial durations: length / v_max times this")
      .add("weight_energy", o.weights.energy, "", 0, 1e9, "w_c: jerk energy")
      .add("weight_time", o.weights.time, "1/s", 0, 1e9, "w_t: total duration")
      .add("weight_velocity", o.weights.velocity, "", 0, 1e12, "speed limit penalty")
      .add("weight_acceleration", o.weights.acceleration, "", 0, 1e12, "acceleration limit penalty")
      .add("weight_obstacle", o.weights.obstacle, "", 0, 1e12, "obstacle clearance penalty")
      .add("weight_swarm", o.weights.swarm, "", 0, 1e12, "w_s: swarm clearance penalty (Eq. 16)")
      .add("weight_comfort", o.weights.comfort, "", 0, 1e12,
           "weak penalty on coming nearer a neighbour than comfort_distance_m")
      .add("comfort_distance_m", o.comfort_distance, "m", 0, 10,
           "the cost pushes gently away from neighbours nearer than this (in the swarm metric) "
           "and off the direction of flight; 0: no push")
      .add("comfort_from_deg", o.comfort_bearings.from_deg, "deg", 0, 180,
           "the comfort push spares neighbours within this of the direction of flight...")
      .add("comfort_to_deg", o.comfort_bearings.to_deg, "deg", 0, 180,
           "...and acts in full beyond this (more than comfort_from_deg)")
      .add("samples_per_piece", o.samples_per_piece, "", 2, 128,
           "penalty samples (trapezoidal intervals) per piece")
      .add("max_iterations", o.solver.max_iterations, "", 1, 100000, "L-BFGS iterations per attempt")
      .add("function_tolerance", o.solver.function_tolerance, "", 1e-12, 0.1,
           "L-BFGS stops when the relative cost decrease falls below")
      .add("lbfgs_memory", o.solver.memory, "", 1, 64, "L-BFGS correction pairs")
      .add("retries", o.retries, "", 0, 5, "re-optimisations with heavier penalties after a failed check")
      .add("retry_weight_factor", o.retry_weight_factor, "", 1, 1000,
           "the failed terms' penalty weights multiply by this with every retry")
      .add("limit_tolerance", o.limit_tolerance, "", 0, 0.5,
           "the check allows speed and acceleration this fraction above the mission's limits")
      .add("check_step_s", o.check_step, "s", 0.001, 0.5, "step of the dense check")
      .add("obstacle_slack_m", o.obstacle_slack, "m", 0, 0.1,
           "the check lets plans come this much nearer an obstacle than the clearance (or than "
           "the drone is, if nearer)")
      .add("obstacle_floor_m", o.obstacle_floor, "m", 0, 5,
           "the slack never takes the required obstacle distance below this (a drone already "
           "nearer must get no nearer)")
      .add("check_horizon_s", o.check_horizon, "s", 0, 100,
           "plans (and the trajectory being flown) are checked this far ahead only; 0: to the end")
      .add("max_time_stretch", o.max_time_stretch, "", 1, 5,
           "an optimum failing only on speed or acceleration is flown with durations stretched by up to this; 1: stop instead")
      .add("evasion_distance_m", o.evasion_distance, "m", 0, 5,
           "evasive stops end this far (and half as far) to the side of the straight stop; 0: brake straight")
      .add("evasion_directions", o.evasion_directions, "", 1, 64, "horizontal directions of the evasive stops")
      .add("evasion_horizon_s", o.evasion_horizon, "s", 0.1, 10,
           "a stop's least distance to the predicted neighbours is judged over this long")
      .add("evasion_gain_m", o.evasion_gain, "m", 0, 1,
           "an evasive stop is taken only if it keeps the neighbours this much farther than braking")
      .add("passing_offset_m", o.passing_offset, "m", 0, 1,
           "the front end and the cost widen each neighbour's clearance by this on the side that "
           "would pass it on the drone's left (in full from a relative speed of the speed limit), "
           "so that two drones pass each other on the right; 0: symmetric")
      .add("keep_right_deg", o.keep_right_deg, "deg", 0, 45,
           "a goal beyond the map is headed for this far right of its bearing, so that drones "
           "converging on a point wheel round it one way; 0: straight for the goal")
      .add("keep_right_detour", o.keep_right_detour, "", 1, 10,
           "keep right only where the guide path reaches that target within this times the "
           "straight distance; else head along the goal's bearing")
      .add("keep_right_stall_s", o.keep_right_stall, "s", 1, 600,
           "keep right is dropped until the goal changes once the drone has flown this long "
           "without coming keep_right_progress_m nearer the goal")
      .add("keep_right_progress_m", o.keep_right_progress, "m", 0.01, 100,
           "the approach to the goal that counts as progress for keep_right_stall_s");
}

TrajOptimizerModule::TrajOptimizerModule(ModuleContext context, Params params)
    : Module("traj_optimizer", context), params_(params), planner_(params.planner) {
  subscribe(channels::kOdometry, &TrajOptimizerModule::on_odometry);
  subscribe(channels::kMission, &TrajOptimizerModule::on_mission);
  subscribe(channels::kLocalMap, &TrajOptimizerModule::on_local_map);
  subscribe(channels::kReplanRequest, &TrajOptimizerModule::on_replan_request);
  if (params_.neighbour_source == "tracker") {
    subscribe(channels::kTracks, &TrajOptimizerModule::on_tracks);
  } else if (params_.neighbour_source == "shared") {
    subscribe(channels::kSwarmTrajectoryIn, &TrajOptimizerModule::on_swarm_trajectory);
  } else {
    throw std::invalid_argument("traj_optimizer: neighbour_source must be tracker or shared");
  }
}

void TrajOptimizerModule::on_odometry(const odometry_t& msg) {
  if (const std::string why = odometry_gate_.check(msg); !why.empty()) throw BadInput(why);
  odometry_ = msg;
  update(std::max(now_utime(), msg.utime));
}

void TrajOptimizerModule::on_mission(const mission_v3_t& msg) {
  const int64_t now = std::max(now_utime(), msg.utime);
  if (const std::string why = mission_problem(msg); !why.empty()) {
    // A valid mission already held is kept; without one, hold still rather than drift.
    if (!mission_ && odometry_) fly(now, planner_.stop(request_at(now), "no valid mission"));
    throw BadInput(why);
  }
  if (!mission_ || !same_mission(*mission_, msg)) replan_requested_ = true;
  mission_ = msg;
  update_fence();
  update(now);
}

void TrajOptimizerModule::on_local_map(const local_map_t& msg) {
  try {
    map_ = std::make_shared<const LocalMapField>(msg);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  map_utime_ = msg.utime;
  update_fence();
  const int64_t now = std::max(now_utime(), msg.utime);
  // A stop may have lacked only this map: try again at once.
  if (last_plan_ && is_stop(last_plan_->outcome)) replan_requested_ = true;
  check_current(now);
  update(now);
}

void TrajOptimizerModule::on_tracks(const track_list_t& msg) {
  try {
    tracks_ = neighbour_prediction::NeighbourPredictor(msg, params_.prediction_horizon_s);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());
  }
  const int64_t now = std::max(now_utime(), msg.utime);
  check_current(now);
  update(now);
}

void TrajOptimizerModule::on_swarm_trajectory(const shared_trajectory_t& msg) {
  if (msg.sender_id == drone_id()) return;  // our own broadcast, looped back
  std::string why;
  auto trajectory = trajectory::PolynomialTrajectory::from_message(msg.trajectory, &why);
  if (!trajectory) throw BadInput(why);
  if (!shared_.count(msg.sender_id) && int(shared_.size()) >= params_.max_shared_senders) {
    throw BadInput("shared trajectory from sender " + std::to_string(msg.sender_id) + ": " +
                   std::to_string(shared_.size()) + " senders kept already (max_shared_senders)");
  }
  shared_.insert_or_assign(msg.sender_id, std::move(*trajectory));
  const int64_t now = std::max(now_utime(), msg.utime);
  check_current(now);
  update(now);
}

void TrajOptimizerModule::on_replan_request(const replan_request_t& msg) {
  replan_requested_ = true;
  update(std::max(now_utime(), msg.utime));
}

void TrajOptimizerModule::update(int64_t now) {
  if (!odometry_ || !mission_) return;
  const bool periodic =
      !current_reaches_goal_ && now - last_plan_utime_ >= seconds_to_utime(params_.replan_period_s);
  if (replan_requested_ || !current_ || periodic) replan(now);
}

void TrajOptimizerModule::replan(int64_t now) {
  const PlanRequest request = request_at(now);
  if (map_ && !request.map) {
    fly(now, planner_.stop(request, "local map older than map_timeout_s"));
  } else if (fenced_map_ && !fenced_map_->contains(request.start.position)) {
    // The front end would fail for the start "in an obstacle"; say what the obstacle is.
    fly(now, planner_.stop(request, "outside the mission's geofence"));
  } else {
    fly(now, planner_.plan(request));
  }
}

void TrajOptimizerModule::fly(int64_t now, PlanResult result) {
  // A straight brake, once begun, is flown to its end while no plan is found. Replanned from the
  // drone's state at every cycle, each new stop began gently again (its first deceleration
  // settled near 0.9 m/s^2, not the limit), so its end moved on with the drone, into the pillar
  // it was braking for (generalisation report seeds 131-150 at 2.0 m/s). It is sent again, so
  // that the flight bridge hears the planner; once it has ended, a new one holds the drone where
  // it is (an ended one would be an expired trajectory to the bridge).
  if (result.outcome == PlanOutcome::kBraking && last_plan_ &&
      last_plan_->outcome == PlanOutcome::kBraking && current_ && now < current_->end_utime()) {
    result.trajectory = *current_;
  }
  const polynomial_trajectory_t msg = result.trajectory.to_message(now, trajectory_id_ + 1);
  // What the consumers would refuse is not sent: the input that led to it is refused instead,
  // and the trajectory flown stays (fuzzing found a stop of infinite duration).
  std::string why;
  if (!trajectory::PolynomialTrajectory::from_message(msg, &why)) {
    throw BadInput("the plan made of this input is no trajectory: " + why);
  }
  ++trajectory_id_;
  current_ = result.trajectory;
  current_reaches_goal_ = result.reaches_goal;
  last_plan_utime_ = now;
  replan_requested_ = false;
  publish(channels::kTrajectory, msg);
  if (params_.neighbour_source == "shared") {
    shared_trajectory_t out{};
    out.utime = now;
    out.sender_id = drone_id();
    out.trajectory = msg;
    publish(channels::kSwarmTrajectoryOut, out);
  }
  const bool news = !last_plan_ || last_plan_->outcome != result.outcome ||
                    last_plan_->reason != result.reason;
  if ((result.outcome != PlanOutcome::kOptimised || !result.reason.empty()) && news) {
    warn(std::string("plan ") + to_string(result.outcome) + ": " + result.reason);
  }
  last_plan_ = std::move(result);
}

void TrajOptimizerModule::check_current(int64_t now) {
  if (!current_ || replan_requested_) return;
  const CheckReport report =
      check_trajectory(*current_, utime_to_seconds(now - current_->start_utime()), fresh_map(now),
                       neighbours(current_->start_utime()), params_.planner.collision_limits());
  if (!report.collision_free) replan_requested_ = true;
}

std::vector<PredictedNeighbour> TrajOptimizerModule::neighbours(int64_t reference_utime) const {
  std::vector<PredictedNeighbour> out;
  // C_s comes with the mission; before a valid one the drone only ever brakes where it is.
  if (!mission_) return out;
  const double clearance = mission_->swarm_clearance_m;
  if (tracks_) {
    const double t_k = utime_to_seconds(tracks_->utime() - reference_utime);
    for (const neighbour_prediction::Neighbour& n : tracks_->neighbours()) {
      const double factor = n.unseen ? params_.unseen_clearance_factor : 1.0;
      out.push_back(PredictedNeighbour::constant_velocity(
          n.position, n.velocity, t_k, params_.prediction_horizon_s, factor * clearance));
    }
  }
  for (const auto& [sender, trajectory] : shared_) {
    out.push_back(shared_neighbour(trajectory, reference_utime, clearance));
  }
  return out;
}

const DistanceField* TrajOptimizerModule::fresh_map(int64_t now) const {
  const bool fresh = map_ && now - map_utime_ <= seconds_to_utime(params_.map_timeout_s);
  if (!fresh) return nullptr;
  return fenced_map_ ? static_cast<const DistanceField*>(&*fenced_map_) : map_.get();
}

void TrajOptimizerModule::update_fence() {
  fenced_map_.reset();
  if (map_ && mission_ && mission_->has_geofence) {
    fenced_map_.emplace(*map_, vector_of(mission_->geofence_min), vector_of(mission_->geofence_max));
  }
}

BoundaryState TrajOptimizerModule::state_at(int64_t utime) const {
  const Eigen::Vector3d position = vector_of(odometry_->pose.position);
  const Eigen::Vector3d velocity = vector_of(odometry_->velocity);
  BoundaryState state;
  // Continue the trajectory being flown while the drone follows it: no jump in the setpoints.
  if (current_ && (current_->at_utime(odometry_->utime).position - position).norm() <=
                      params_.max_tracking_error_m) {
    const trajectory::FlatState s = current_->at_utime(utime);
    state.position = s.position;
    state.velocity = s.velocity;
    state.acceleration = s.acceleration;
    return state;
  }
  state.position = position + velocity * utime_to_seconds(utime - odometry_->utime);
  state.velocity = velocity;
  return state;
}

PlanRequest TrajOptimizerModule::request_at(int64_t now) const {
  PlanRequest request;
  request.start_utime = now + seconds_to_utime(params_.start_lead_s);
  request.start = state_at(request.start_utime);
  if (mission_) {
    request.goal = vector_of(mission_->goal);
    request.max_velocity = mission_->max_velocity_mps;
    request.max_acceleration = mission_->max_acceleration_mps2;
  } else {
    request.goal = request.start.position;
    request.max_acceleration = params_.brake_deceleration_mps2;
  }
  request.map = fresh_map(now);
  request.neighbours = neighbours(request.start_utime);
  return request;
}

}  // namespace mpcde::traj_optimizer
