#include "mpcde/yaw_planner/yaw_planner_module.hpp"

#include "mpcde/geometry/angles.hpp"

#include "mpcde/replan_request_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/yaw_plan_t.hpp"

#include <cmath>
#include <stdexcept>

namespace mpcde::yaw_planner {
namespace {

using geometry::kDegree;

yaw_plan_t to_message(const YawPlan& plan) {
  yaw_plan_t msg{};
  msg.utime = plan.start_utime;
  msg.mode = int8_t(plan.mode);
  msg.safety_margin_s = plan.safety_margin_s;
  msg.safe_time_s = plan.safe_time_s;
  msg.step_s = plan.step_s;
  set_array(msg.yaw, msg.num_steps, plan.yaw);
  set_array(msg.yaw_rate, msg.num_steps, plan.yaw_rate);
  return msg;
}

}  // namespace

void Params::declare(ParamSet& p) {
  PlannerParams& q = planner;
  p.add("planner", planner_kind, {"mpcde", "zhou", "heading"},
        "mpcde: Alg. 1; zhou: the lattice for information gain alone, no safety metric "
        "(RAPTOR/FUEL); heading: camera along the trajectory's heading")
      .add("enable_tracking", q.rules.enable_tracking,
           "false: the margin never forces the camera back to the heading (ablation)")
      .add("enable_exploring", q.rules.enable_exploring, "false: never explore (ablation)")
      .add("enable_observing", q.rules.enable_observing, "false: never observe (ablation)")
      .add("plan_rate_hz", plan_rate_hz, "Hz", 1, 100, "planning rate in module time, on odometry")
      .add("step_s", q.step_s, "s", 0.01, 1,
           "t_psi: spacing of the plan's samples and lattice layers")
      .add("horizon_steps", q.horizon_steps, "", 1, 100,
           "n: samples after the first, lattice layers")
      .add(
          "candidate_yaws", q.candidate_yaws, "", 1, 1024,
          "m: candidate yaws per lattice layer; 2 pi / m must be under the mission's yaw-rate limit times step_s to turn")
      .add("switch_epsilon", q.switch_epsilon, "", 0.1, 10,
           "epsilon of tau_t = epsilon pi / yaw_rate_max (Eq. 2)")
      .add("hysteresis_s", q.hysteresis_s, "s", 0, 5,
           "look away at margin >= tau_t + this, back to the heading at <= tau_t")
      .add("clearance", clearance, {"esdf", "horizontal", "volumetric"},
           "d_free of Eq. 1: esdf, to occupied cells in the point's layer of cells (the paper's "
           "ESDF); horizontal, to occupied-or-unknown cells in that layer (paper reading R8); volumetric, "
           "LocalMap::free_distance (floor and ceiling count)")
      .add("inflation_radius_m", inflation_radius_m, "m", 0, 5,
           "vehicle radius subtracted from map distances (LOCAL_MAP carries none; the depth "
           "mapper's own default is the same)")
      .add("safety_sample_step_s", q.safety.sample_step_s, "s", 0.005, 1,
           "spacing of the trajectory samples of S(tau) and of the safe-point search")
      .add("max_safe_time_s", q.safety.max_safe_time_s, "s", 0.1, 60,
           "tau_s is searched up to this far ahead")
      .add("weight_exploration", q.weights.exploration, "", 0, 10, "alpha: coverage reward E_m")
      .add("weight_visibility", q.weights.visibility, "", 0, 10,
           "beta: neighbour visibility reward V_m")
      .add("weight_heading", q.weights.heading, "", 0, 10,
           "gamma: reward for facing the heading; breaks ties where nothing is to be gained")
      .add("horizontal_fov_deg", horizontal_fov_deg, "deg", 1, 360,
           "camera's horizontal field of view")
      .add("vertical_fov_deg", vertical_fov_deg, "deg", 1, 180, "camera's vertical field of view")
      .add("camera_range_m", q.camera.range_m, "m", 0.1, 100, "neighbours farther are not seen")
      .add("coverage_range_m", q.coverage.range_m, "m", 0.1, 100,
           "coverage estimate's reach: the mapper's no-return clearing range")
      .add("coverage_rays_per_fov", q.coverage.rays_per_fov, "", 1, 3600,
           "angular bins (rays) per horizontal field of view of the coverage estimate")
      .add("coverage_window_s", q.coverage.window_s, "s", 0, 60,
           "executed views this recent count as covered (Eq. 3's window)")
      .add("hold_time_s", q.hold_time_s, "s", 0, 10,
           "t_hold: a neighbour seen this recently is in V")
      .add("distance_epsilon_m", q.distance_epsilon_m, "m", 0.001, 10,
           "epsilon of the weights 1 / (d + epsilon) of Eqs. 4 and 6")
      .add("tight_glance_deg", tight_glance_deg, "deg", 0, 90,
           "under a tight margin the camera still explores or observes this far off the heading "
           "(mpcde only; must be under half horizontal_fov_deg, so the way ahead stays in the "
           "image); 0: the heading alone (the paper)")
      .add("enable_watching", enable_watching,
           "mpcde only: glance at the bearing from which an unseen neighbour could soonest be "
           "within the mission's C_s (false: the paper's modes alone)")
      .add("watch_lead_s", q.watch.lead_s, "s", 0, 10,
           "look at a bearing when a neighbour unseen there, at the speed limit, could be within "
           "the mission's C_s this soon (camera_range_m seen at the last look)")
      .add("watch_known_lead_s", q.watch.known_lead_s, "s", 0, 10,
           "look at a tracked neighbour lost from view (unseen for hold_time_s) when it could be "
           "within the mission's C_s this soon, before any empty bearing")
      .add("watch_empty_bearings", q.watch.empty_bearings,
           "the watch also looks at bearings no track is at (false: only at tracked neighbours "
           "lost from view)")
      .add("watch_dwell_s", q.watch.dwell_s, "s", 0, 2,
           "a bearing held this long in view counts as seen")
      .add("watch_max_offset_deg", watch_max_offset_deg, "deg", 0, 180,
           "under a tight margin a look turns at most this far off the heading")
      .add("watch_bound_by_margin", q.watch.bound_by_margin,
           "past the angle that keeps the way ahead in the image a look turns only as far as it "
           "can turn out, dwell and turn back within the decision margin")
      .add("heading_min_speed_mps", q.heading_min_speed_mps, "m/s", 0, 5,
           "the trajectory slower than this: its heading is held")
      .add("prediction_horizon_s", prediction_horizon_s, "s", 0.05, 10,
           "neighbour predictions are held beyond this (paper reading R7)")
      .add("map_timeout_s", map_timeout_s, "s", 0.05, 10, "an older local map is not used")
      .add("tracks_timeout_s", tracks_timeout_s, "s", 0.05, 10, "older tracks are not used");
}

PlannerParams Params::planner_params() const {
  PlannerParams q = planner;
  if (planner_kind == "mpcde") {
    q.rules.kind = PlannerKind::kMpcde;
  } else if (planner_kind == "zhou") {
    q.rules.kind = PlannerKind::kZhou;
  } else if (planner_kind == "heading") {
    q.rules.kind = PlannerKind::kHeading;
  } else {
    throw std::invalid_argument("yaw_planner: planner must be mpcde, zhou or heading");
  }
  if (clearance == "esdf") {
    q.safety.clearance = Clearance::kHorizontalObstacles;
  } else if (clearance == "horizontal") {
    q.safety.clearance = Clearance::kHorizontal;
  } else if (clearance == "volumetric") {
    q.safety.clearance = Clearance::kVolumetric;
  } else {
    throw std::invalid_argument("yaw_planner: clearance must be esdf, horizontal or volumetric");
  }
  q.camera.horizontal_fov_rad = horizontal_fov_deg * kDegree;
  q.camera.vertical_fov_rad = vertical_fov_deg * kDegree;
  q.tight_glance_rad = tight_glance_deg * kDegree;
  q.watch.max_offset_rad = watch_max_offset_deg * kDegree;
  q.rules.enable_watching = enable_watching;
  return q;
}

YawPlannerModule::YawPlannerModule(ModuleContext context, Params params)
    : Module("yaw_planner", context),
      params_(params),
      planner_(params.planner_params()),
      plan_schedule_(params.plan_rate_hz) {
  subscribe(channels::kOdometry, &YawPlannerModule::on_odometry);
  subscribe(channels::kLocalMap, &YawPlannerModule::on_local_map);
  subscribe(channels::kTracks, &YawPlannerModule::on_tracks);
  subscribe(channels::kTrajectory, &YawPlannerModule::on_trajectory);
  subscribe(channels::kMission, &YawPlannerModule::on_mission);
}

void YawPlannerModule::on_mission(const mission_v3_t& msg) {
  // v_max of Eq. 1 is the speed limit the drone is flying under; yaw_rate_max and C_s are the
  // flight's too.
  if (const std::string why = mission_problem(msg); !why.empty()) throw BadInput(why);
  // A rejected mission leaves the previous limits.
  speed_limit_mps_ = msg.max_velocity_mps;
  if (const std::string w = planner_.set_limits(msg.max_yaw_rate_rad_s, msg.swarm_clearance_m);
      !w.empty()) {
    warn(w);
  }
}

void YawPlannerModule::on_local_map(const local_map_t& msg) {
  try {
    map_ = local_map::LocalMap::from_message(msg, params_.inflation_radius_m);
  } catch (const std::invalid_argument& e) {
    throw BadInput(e.what());  // the previous map stays until it is too old
  }
  map_utime_ = msg.utime;
}

void YawPlannerModule::on_tracks(const track_list_t& msg) {
  try {
    tracks_.emplace(msg, params_.prediction_horizon_s);
    tracks_rejected_ = false;
  } catch (const std::invalid_argument& e) {
    // Where the neighbours are is unknown now: the camera looks ahead until tracks are usable.
    tracks_.reset();
    tracks_rejected_ = true;
    throw BadInput(e.what());
  }
}

void YawPlannerModule::on_trajectory(const polynomial_trajectory_t& msg) {
  std::string why;
  auto trajectory = trajectory::PolynomialTrajectory::from_message(msg, &why);
  if (!trajectory) throw BadInput(why);
  trajectory_ = std::move(*trajectory);
}

void YawPlannerModule::on_odometry(const odometry_t& msg) {
  if (const std::string why = odometry_gate_.check(msg); !why.empty()) throw BadInput(why);
  if (!plan_schedule_.due(msg.utime)) return;
  plan(std::max(now_utime(), msg.utime), msg);
}

std::string YawPlannerModule::shortcomings(bool map_fresh, bool tracks_fresh) const {
  std::string out;
  auto add = [&out](const std::string& what) { out += (out.empty() ? "" : "; ") + what; };
  if (!trajectory_) add("no trajectory: holding the yaw");
  if (speed_limit_mps_ == 0) add("no mission: tracking");
  if (!map_) add("no local map: tracking");
  if (map_ && !map_fresh) add("local map older than map_timeout_s: tracking");
  if (tracks_rejected_) add("tracks rejected: tracking");
  if (tracks_ && !tracks_fresh) add("tracks older than tracks_timeout_s: no neighbours");
  return out;
}

void YawPlannerModule::plan(int64_t now, const odometry_t& odometry) {
  const bool map_fresh = map_ && now - map_utime_ <= seconds_to_utime(params_.map_timeout_s);
  const bool tracks_fresh =
      tracks_ && now - tracks_->utime() <= seconds_to_utime(params_.tracks_timeout_s);
  PlannerInput input;
  input.now_utime = now;
  input.position = to_isometry(odometry.pose).translation();
  input.measured_yaw = yaw_of(odometry.pose);
  input.map = map_fresh ? &*map_ : nullptr;
  input.trajectory = trajectory_ ? &*trajectory_ : nullptr;
  input.neighbours = tracks_fresh ? &*tracks_ : nullptr;
  input.speed_limit_mps = speed_limit_mps_;
  input.force_tracking = tracks_rejected_;
  last_plan_ = planner_.plan(input);

  const std::string missing = shortcomings(map_fresh, tracks_fresh);
  if (missing != last_shortcomings_ && !missing.empty()) warn(missing);
  last_shortcomings_ = missing;

  publish(channels::kYawPlan, to_message(*last_plan_));
  if (last_plan_->replan_reasons != 0) {
    replan_request_t request{};
    request.utime = now;
    request.reasons = last_plan_->replan_reasons;
    request.safety_margin_s = last_plan_->safety_margin_s;
    request.nearest_neighbour_m = last_plan_->nearest_neighbour_m;
    publish(channels::kReplanRequest, request);
  }
}

}  // namespace mpcde::yaw_planner
