// The yaw planner's LCM shell: ODOMETRY, LOCAL_MAP, TRACKS, TRAJECTORY and MISSION in; YAW_PLAN (every
// planning period of module time, on odometry) and REPLAN_REQUEST (when Alg. 1 line 13 holds)
// out.
#pragma once

#include "mpcde/geometry/angles.hpp"
#include "mpcde/yaw_planner/yaw_planner.hpp"

#include "mpcde/local_map_t.hpp"
#include "mpcde/mission_v3_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"
#include "mpcde/track_list_t.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace mpcde::yaw_planner {

struct Params {
  PlannerParams planner;
  std::string planner_kind = "mpcde";    // mpcde | zhou | heading
  std::string clearance = "horizontal";  // esdf | horizontal | volumetric
  double horizontal_fov_deg = planner.camera.horizontal_fov_rad / geometry::kDegree;
  double vertical_fov_deg = planner.camera.vertical_fov_rad / geometry::kDegree;
  double tight_glance_deg = 30;
  bool enable_watching = true;  // the watch (not in the paper; decisions.md)
  double watch_max_offset_deg = planner.watch.max_offset_rad * 180 / M_PI;
  double plan_rate_hz = 10;
  double inflation_radius_m = 0.15;  // the depth mapper's
  double map_timeout_s = 1.0;
  double tracks_timeout_s = 1.0;
  double prediction_horizon_s = 1.2;  // paper reading R7
  void declare(ParamSet& p);
  // PLANNER with the choices and angles above applied. Throws std::invalid_argument on a choice
  // that is not one of the listed.
  PlannerParams planner_params() const;
};

class YawPlannerModule : public Module {
 public:
  using Params = yaw_planner::Params;
  // Throws std::invalid_argument on inconsistent parameters.
  YawPlannerModule(ModuleContext context, Params params);

  // The newest plan; nullptr before the first.
  const YawPlan* last_plan() const { return last_plan_ ? &*last_plan_ : nullptr; }

 private:
  void on_odometry(const odometry_t& msg);
  void on_local_map(const local_map_t& msg);
  void on_tracks(const track_list_t& msg);
  void on_trajectory(const polynomial_trajectory_t& msg);
  void on_mission(const mission_v3_t& msg);
  void plan(int64_t now, const odometry_t& odometry);
  // What the plan had to do without, "" when nothing.
  std::string shortcomings(bool map_fresh, bool tracks_fresh) const;

  Params params_;
  YawPlanner planner_;
  std::optional<local_map::LocalMap> map_;
  int64_t map_utime_ = 0;
  std::optional<trajectory::PolynomialTrajectory> trajectory_;
  std::optional<neighbour_prediction::NeighbourPredictor> tracks_;
  double speed_limit_mps_ = 0;  // m/s, the mission's; 0 before the first
  bool tracks_rejected_ = false;  // the newest TRACKS could not be used
  OdometryGate odometry_gate_;
  RateSchedule plan_schedule_;
  std::string last_shortcomings_;
  std::optional<YawPlan> last_plan_;
};

}  // namespace mpcde::yaw_planner
