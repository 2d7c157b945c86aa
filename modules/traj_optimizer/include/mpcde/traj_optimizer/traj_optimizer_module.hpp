// The trajectory optimiser's LCM shell: ODOMETRY, MISSION, LOCAL_MAP, TRACKS (or, for the
// communicating baselines, SWARM_TRAJECTORY_IN) and REPLAN_REQUEST in; TRAJECTORY out (and
// SWARM_TRAJECTORY_OUT for the baselines). Replans on request, when the trajectory being flown
// fails a check against the newest map or predictions, when the mission changes, and
// periodically until the trajectory ends at the goal.
#pragma once

#include "mpcde/traj_optimizer/local_map_field.hpp"
#include "mpcde/traj_optimizer/trajectory_planner.hpp"

#include "mpcde/local_map_t.hpp"
#include "mpcde/mission_v3_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/replan_request_t.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"
#include "mpcde/shared_trajectory_t.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/neighbour_prediction/neighbour_predictor.hpp"

#include <map>
#include <memory>
#include <optional>
#include <string>

namespace mpcde::traj_optimizer {

struct Params {
  PlannerParams planner;
  double replan_period_s = 0.5;         // s, periodic replanning while not heading for the goal
  double start_lead_s = 0.05;           // s, a new trajectory starts this long after module time
  double max_tracking_error_m = 0.5;    // m, farther off the trajectory: plan from odometry
  double map_timeout_s = 1.0;           // s, an older map is not planned with: brake
  double prediction_horizon_s = 1.2;    // s, neighbour predictions are held beyond (paper reading R7)
  double unseen_clearance_factor = 1.2; // clearance factor for unseen tracks (paper reading R13)
  double brake_deceleration_mps2 = 2.0; // m/s^2, braking before any valid mission gave a limit
  std::string neighbour_source = "tracker";  // tracker | shared (communicating baselines)
  int max_shared_senders = 64;  // shared: trajectories of at most this many senders are kept
  void declare(ParamSet& p);
};

class TrajOptimizerModule : public Module {
 public:
  using Params = traj_optimizer::Params;
  TrajOptimizerModule(ModuleContext context, Params params);

  // The newest plan (nullptr before the first): its outcome and reason say what is flown.
  const PlanResult* last_plan() const { return last_plan_ ? &*last_plan_ : nullptr; }

 private:
  void on_odometry(const odometry_t& msg);
  void on_mission(const mission_v3_t& msg);
  void on_local_map(const local_map_t& msg);
  void on_tracks(const track_list_t& msg);
  void on_swarm_trajectory(const shared_trajectory_t& msg);
  void on_replan_request(const replan_request_t& msg);

  // Replans at NOW if a replan is due and there is something to plan for.
  void update(int64_t now);
  void replan(int64_t now);
  void fly(int64_t now, PlanResult result);
  // Asks for a replan when the trajectory being flown no longer passes the collision check.
  void check_current(int64_t now);
  // Neighbours on the clock of REFERENCE_UTIME (their t = 0).
  std::vector<PredictedNeighbour> neighbours(int64_t reference_utime) const;
  // The map planned with (within the geofence) when it is no older than map_timeout_s.
  const DistanceField* fresh_map(int64_t now) const;
  void update_fence();  // after a new map or mission
  // The state to plan from at UTIME: the trajectory being flown while the drone follows it,
  // else odometry.
  BoundaryState state_at(int64_t utime) const;
  // A plan request at NOW for the current mission (without one: holding where the drone is).
  PlanRequest request_at(int64_t now) const;

  Params params_;
  TrajectoryPlanner planner_;
  std::optional<odometry_t> odometry_;
  OdometryGate odometry_gate_;
  std::optional<mission_v3_t> mission_;
  std::shared_ptr<const LocalMapField> map_;
  std::optional<GeofencedField> fenced_map_;  // map_ within the mission's geofence, if it has one
  int64_t map_utime_ = 0;
  std::optional<neighbour_prediction::NeighbourPredictor> tracks_;
  std::map<int32_t, trajectory::PolynomialTrajectory> shared_;  // newest per sender
  std::optional<trajectory::PolynomialTrajectory> current_;
  bool current_reaches_goal_ = false;
  int64_t last_plan_utime_ = 0;
  bool replan_requested_ = false;
  int64_t trajectory_id_ = 0;
  std::optional<PlanResult> last_plan_;
};

}  // namespace mpcde::traj_optimizer
