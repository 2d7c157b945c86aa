#include "mpcde/yaw_planner/yaw_planner.hpp"

#include "mpcde/yaw_planner/yaw_lattice.hpp"
#include "mpcde/yaw_planner/yaw_math.hpp"

#include "mpcde/replan_request_t.hpp"
#include "mpcde/runtime/messages.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpcde::yaw_planner {
namespace {

// How far off the camera's axis a bearing is in view: half the field of view less a margin for
// the detector, which needs the whole box.
double in_view_rad(const CameraModel& camera) {
  constexpr double kDetectorMargin = 5 * M_PI / 180;
  return 0.5 * camera.horizontal_fov_rad - kDetectorMargin;
}

}  // namespace

double PlannerParams::switching_threshold_s() const {
  return switch_epsilon * M_PI / max_yaw_rate_rad_s;
}

std::optional<double> YawPlan::yaw_at(int64_t utime) const {
  if (yaw.empty()) return std::nullopt;
  const double s = utime_to_seconds(utime - start_utime) / step_s;
  const double last = double(yaw.size() - 1);
  if (s < 0 || s > last) return std::nullopt;
  const std::size_t k = std::min(std::size_t(s), yaw.size() - 1);
  if (k + 1 == yaw.size()) return yaw.back();
  return wrap_angle(yaw[k] + (s - double(k)) * yaw_difference(yaw[k + 1], yaw[k]));
}

YawPlanner::YawPlanner(PlannerParams params)
    : params_(params),
      margin_switch_(params.switching_threshold_s(), params.hysteresis_s),
      coverage_(params.camera.horizontal_fov_rad, params.coverage),
      watch_(params.camera.horizontal_fov_rad, params.watch) {
  if (!(params.max_yaw_rate_rad_s > 0) || !(params.step_s > 0) || params.horizon_steps < 1 ||
      params.candidate_yaws < 1 || !(params.safety.sample_step_s > 0)) {
    throw std::invalid_argument(
        "yaw planner: yaw rate, step, horizon, candidates and sample step must be positive");
  }
  if (!(params.tight_glance_rad >= 0) ||
      !(params.tight_glance_rad < 0.5 * params.camera.horizontal_fov_rad)) {
    throw std::invalid_argument(
        "yaw planner: the tight-margin glance must be at least 0 and under half the horizontal "
        "field of view, or the way ahead leaves the image");
  }
}

std::string YawPlanner::set_limits(double max_yaw_rate_rad_s, double swarm_clearance_m) {
  if (!(max_yaw_rate_rad_s > 0) || !std::isfinite(max_yaw_rate_rad_s) || !(swarm_clearance_m > 0) ||
      !std::isfinite(swarm_clearance_m)) {
    throw std::invalid_argument("yaw planner: the yaw-rate limit and C_s must be positive and finite");
  }
  params_.max_yaw_rate_rad_s = max_yaw_rate_rad_s;
  params_.swarm_clearance_m = swarm_clearance_m;
  margin_switch_.set_threshold(params_.switching_threshold_s());
  const double finest_turn = 2 * M_PI / params_.candidate_yaws;
  if (params_.max_step_rad() >= finest_turn) return "";
  return "the mission's yaw-rate limit " + std::to_string(max_yaw_rate_rad_s) +
         " rad/s turns less per step than the lattice's finest turn: exploring and observing "
         "cannot turn (raise candidate_yaws to at least " +
         std::to_string(int(std::ceil(2 * M_PI / params_.max_step_rad()))) + ")";
}

YawPlanner::Horizon YawPlanner::sample_horizon(const trajectory::PolynomialTrajectory& trajectory,
                                               int64_t now, double start_yaw) const {
  Horizon h;
  double heading = start_yaw;
  for (int i = 0; i <= params_.horizon_steps; ++i) {
    const trajectory::FlatState s = trajectory.at_utime(now + seconds_to_utime(i * params_.step_s));
    if (s.velocity.head<2>().norm() > params_.heading_min_speed_mps) {
      heading = std::atan2(s.velocity.y(), s.velocity.x());
    }
    h.positions.push_back(s.position);
    h.headings.push_back(heading);
  }
  return h;
}

std::vector<double> YawPlanner::follow(double start, const std::vector<double>& targets) const {
  std::vector<double> yaws{wrap_angle(start)};
  for (std::size_t i = 1; i < targets.size(); ++i) {
    yaws.push_back(step_towards(yaws.back(), targets[i], params_.max_step_rad()));
  }
  return yaws;
}

std::vector<Sighting> YawPlanner::sightings(const PlannerInput& input, const Horizon& horizon,
                                            int i, const std::vector<std::size_t>& targets) const {
  std::vector<Sighting> out;
  const int64_t t = input.now_utime + seconds_to_utime(i * params_.step_s);
  for (std::size_t k : targets) {
    out.push_back(sight(params_.camera, horizon.positions[i], input.neighbours->position_at(k, t)));
  }
  return out;
}

std::vector<double> YawPlanner::observing_yaws(const PlannerInput& input, const Horizon& horizon,
                                               const std::vector<std::size_t>& seen, double start,
                                               double envelope) const {
  std::vector<double> targets{start};
  for (int i = 1; i <= params_.horizon_steps; ++i) {
    // Where the bearings cancel out, keep turning towards the last direction that had one.
    const double target =
        observing_yaw(sightings(input, horizon, i, seen), params_.distance_epsilon_m)
            .value_or(targets.back());
    const double heading = horizon.headings[i];
    targets.push_back(
        wrap_angle(heading + std::clamp(yaw_difference(target, heading), -envelope, envelope)));
  }
  return follow(start, targets);
}

std::optional<double> YawPlanner::watch_bearing(const PlannerInput& input,
                                               const Horizon& horizon,
                                               const std::vector<std::size_t>& seen_now,
                                               const std::vector<std::size_t>& unseen,
                                               double start, double reach) const {
  const int64_t now = input.now_utime;
  const double heading = horizon.headings[0];
  const double speed = input.trajectory->at_utime(now).velocity.head<2>().norm();
  const double v_n = input.speed_limit_mps;
  // When each tracked neighbour could be within C_s by the watch's rule (coming straight at the
  // drone at the speed limit): the soonest of those seen within t_hold, and of those not; and the
  // bearings of those in view that could be within C_s within known_lead_s.
  struct Soonest {
    double left = std::numeric_limits<double>::infinity();
    double bearing = 0;
  } seen, lost;
  std::vector<double> near_in_view;
  auto soonest_of = [&](const std::vector<std::size_t>& neighbours, Soonest& soonest,
                        std::vector<double>* near) {
    for (std::size_t k : neighbours) {
      const Eigen::Vector3d d = input.neighbours->position_at(k, now) - input.position;
      const double bearing = std::atan2(d.y(), d.x());
      const double closing = v_n + speed * std::cos(yaw_difference(bearing, heading));
      if (!(closing > 0)) continue;
      const double left = std::max(0.0, d.head<2>().norm() - params_.swarm_clearance_m) / closing;
      if (left < soonest.left) soonest = {left, bearing};
      if (near && left < params_.watch.known_lead_s) near->push_back(bearing);
    }
  };
  soonest_of(seen_now, seen, &near_in_view);
  soonest_of(unseen, lost, nullptr);
  // A look never takes the camera off a near neighbour in view: one that is there comes before
  // one that may be (the demo's seed 1 collided when a drone looked away from a neighbour 1.4 m
  // off at an empty bearing). In view: within half the field of view, less a margin for the
  // detector's box.
  const double half_view = in_view_rad(params_.camera);
  auto keeps_near_in_view = [&](double bearing) {
    const double look = watch_.aim(bearing, heading, reach);
    for (double b : near_in_view) {
      if (std::abs(yaw_difference(b, look)) > half_view) return false;
    }
    return true;
  };
  // A neighbour the drone knows of and has lost from view comes first: it is there, where an
  // empty bearing only may hold one, and the tracker drops what it does not see again.
  if (lost.left < params_.watch.known_lead_s && keeps_near_in_view(lost.bearing)) {
    return lost.bearing;
  }
  if (!params_.watch.empty_bearings) return std::nullopt;
  // An empty bearing, if what may come from it comes sooner than any neighbour in view could.
  const std::optional<WatchNeed> need =
      watch_.most_urgent({now, heading, start, reach, params_.max_yaw_rate_rad_s, speed, v_n,
                          params_.camera.range_m, params_.swarm_clearance_m});
  if (need && need->time_left_s < seen.left && keeps_near_in_view(need->bearing)) {
    return need->bearing;
  }
  return std::nullopt;
}

double YawPlanner::watch_reach(double decision_margin_s) const {
  const WatchParams& w = params_.watch;
  if (!w.bound_by_margin) return w.max_offset_rad;
  // Past in_view_rad the way ahead leaves the image; the look must turn out, dwell and come back.
  const double time_aside = std::max(0.0, decision_margin_s - w.dwell_s);
  return std::min(w.max_offset_rad,
                  std::max(0.0, in_view_rad(params_.camera)) + 0.5 * params_.max_yaw_rate_rad_s * time_aside);
}

std::vector<double> YawPlanner::watching_yaws(const Horizon& horizon, double bearing,
                                              double start, double reach) const {
  std::vector<double> targets{start};
  for (int i = 1; i <= params_.horizon_steps; ++i) {
    targets.push_back(watch_.aim(bearing, horizon.headings[i], reach));
  }
  return follow(start, targets);
}

std::vector<double> YawPlanner::exploring_yaws(const PlannerInput& input, const Horizon& horizon,
                                               const std::vector<std::size_t>& targets,
                                               double start, double envelope) {
  const int n = params_.horizon_steps;
  const YawLattice lattice{start, n, params_.candidate_yaws, params_.max_step_rad()};
  const int m = lattice.candidates;
  // Zhou et al.'s yaw: information gain alone.
  RewardWeights w = params_.weights;
  if (params_.rules.kind == PlannerKind::kZhou) w = {1.0, 0.0, params_.weights.heading};

  std::vector<int> bins(m);
  for (int j = 0; j < m; ++j) bins[j] = coverage_.bin_of(lattice.yaw(j));
  // E_m (Eq. 3, paper reading R11): the new area the union of the sectors along the path gains with the
  // edge, that union taken as the sweep from the start yaw to the path's current yaw. A path
  // passes every yaw between the start and where it is, so this is exact for sweeps in one
  // direction and less than the truth for the others: no path is paid twice for the same area,
  // and an edge's reward depends on its two ends only, so the dynamic programme stays exact.
  // Scaled by what the lattice's largest turn adds when everything in range is new.
  std::vector<ViewFan> fans;
  double full_turn_cells = 1;
  if (input.map && w.exploration > 0) {
    const CoverageSnapshot snapshot = coverage_.snapshot(*input.map);
    for (int i = 1; i <= n; ++i) fans.push_back(snapshot.fan(horizon.positions[i]));
    int largest_offset = 0;
    for (int d : lattice.step_offsets()) largest_offset = std::max(largest_offset, std::abs(d));
    const double turn_bins = largest_offset * lattice.spacing() * coverage_.bins() / (2 * M_PI);
    full_turn_cells = std::max(1.0, std::round(turn_bins) * snapshot.cells_per_bin());
  }
  // Eq. 4's triangular kernel, 1 at the first step down to 1/n at the last, weighs E_m too: the
  // sweep's gains telescope, and without it a plan could put its sweep off to the end of the
  // horizon, and every next plan again.
  auto kernel = [n](int layer) { return double(n - layer + 1) / n; };
  // V_m and H per node; outside the envelope a node costs more than any path can gain, in
  // proportion to how far out it is, so a path that starts outside turns back at full rate.
  constexpr double kOutsideEnvelopePerRad = 100;
  std::vector<std::vector<double>> node_reward(n + 1, std::vector<double>(m, 0.0));
  for (int i = 1; i <= n; ++i) {
    const std::vector<Sighting> seen = sightings(input, horizon, i, targets);
    for (int k = 0; k < m; ++k) {
      const double yaw = lattice.yaw(k);
      const double off_heading = std::abs(yaw_difference(yaw, horizon.headings[i]));
      node_reward[i][k] =
          w.visibility * kernel(i) *
              visibility_share(params_.camera, seen, yaw, params_.distance_epsilon_m) +
          w.heading * (1 - off_heading / M_PI) -
          kOutsideEnvelopePerRad * std::max(0.0, off_heading - envelope);
    }
  }
  const LatticePath path = best_path(lattice, [&](int layer, int from, int to) {
    double gained = 0;
    if (!fans.empty()) {
      const ViewFan& fan = fans[layer - 1];
      const int cells = fan.swept(bins[0], bins[to]) - fan.swept(bins[0], bins[from]);
      gained = std::clamp(cells / full_turn_cells, -1.0, 1.0);
    }
    return w.exploration * kernel(layer) * gained + node_reward[layer][to];
  });
  std::vector<double> yaws{lattice.yaw(0)};
  for (int j : path.candidates) yaws.push_back(lattice.yaw(j));
  return yaws;
}

void YawPlanner::set_samples(YawPlan& plan, std::vector<double> yaws) const {
  plan.yaw_rate.assign(yaws.size(), 0.0);
  for (std::size_t k = 0; k + 1 < yaws.size(); ++k) {
    plan.yaw_rate[k] = yaw_difference(yaws[k + 1], yaws[k]) / params_.step_s;
  }
  plan.yaw = std::move(yaws);
}

YawPlan YawPlanner::plan(const PlannerInput& input) {
  const int64_t now = input.now_utime;
  const double start =
      (last_plan_ ? last_plan_->yaw_at(now) : std::nullopt).value_or(wrap_angle(input.measured_yaw));
  coverage_.record_view(now, input.position, input.measured_yaw);
  watch_.record(now, input.measured_yaw);

  YawPlan plan;
  plan.start_utime = now;
  plan.step_s = params_.step_s;
  // A, and V: the active neighbours seen within t_hold (Alg. 1 lines 1-2).
  std::vector<std::size_t> active, seen, unseen;
  if (input.neighbours) {
    for (std::size_t k = 0; k < input.neighbours->neighbours().size(); ++k) {
      active.push_back(k);
      const int64_t last_seen = input.neighbours->neighbours()[k].last_seen_utime;
      (utime_to_seconds(now - last_seen) < params_.hold_time_s ? seen : unseen).push_back(k);
      const double d = (input.neighbours->position_at(k, now) - input.position).norm();
      plan.nearest_neighbour_m = std::min(plan.nearest_neighbour_m, d);
    }
  }
  if (plan.nearest_neighbour_m < params_.swarm_clearance_m) {
    plan.replan_reasons |= replan_request_t::REASON_NEIGHBOUR_CLOSE;
  }

  if (!input.trajectory) {
    // Nothing to follow and no margin to spend: hold the yaw.
    margin_switch_.update(0);
    set_samples(plan, std::vector<double>(params_.horizon_steps + 1, start));
    last_plan_ = plan;
    return plan;
  }
  const Horizon horizon = sample_horizon(*input.trajectory, now, start);
  const bool has_margin = input.map && input.speed_limit_mps > 0;
  if (has_margin) {
    const SafetyProfile safety = evaluate_safety(*input.map, *input.trajectory, now,
                                                 input.speed_limit_mps, params_.safety);
    plan.safety_margin_s = safety.margin_now_s();
    plan.safe_time_s = safety.safe_time_s;
    plan.decision_margin_s = safety.decision_margin_s;
  }
  if (plan.safety_margin_s <= params_.switching_threshold_s()) {
    plan.replan_reasons |= replan_request_t::REASON_SAFETY_MARGIN;
  }
  ModeSituation situation{margin_switch_.update(plan.decision_margin_s), int(active.size()),
                          int(seen.size()), input.force_tracking};
  plan.mode = choose_mode(params_.rules, situation);
  const bool margin_tight = has_margin && !situation.margin_generous;
  // Tracking for the margin alone: glance where Alg. 1 would look with a generous margin.
  Mode looking = plan.mode;
  double envelope = M_PI;
  // Not without a map or a mission: no margin at all is not a tight one.
  if (plan.mode == Mode::kTracking && params_.rules.kind == PlannerKind::kMpcde &&
      params_.tight_glance_rad > 0 && margin_tight &&
      !situation.force_tracking) {
    situation.margin_generous = true;
    looking = choose_mode(params_.rules, situation);
    envelope = params_.tight_glance_rad;
  }
  // Only where the margin holds the camera to the heading: with a generous one Alg. 1 may look
  // anywhere, and its exploring looks for the unseen neighbours and area.
  if (params_.rules.kind == PlannerKind::kMpcde && params_.rules.enable_watching &&
      plan.mode == Mode::kTracking && margin_tight && !situation.force_tracking) {
    const double reach = watch_reach(plan.decision_margin_s);
    if (const std::optional<double> bearing =
            watch_bearing(input, horizon, seen, unseen, start, reach)) {
      plan.mode = Mode::kWatching;
      set_samples(plan, watching_yaws(horizon, *bearing, start, reach));
      last_plan_ = plan;
      return plan;
    }
  }
  switch (looking) {
    case Mode::kWatching:  // not a mode choose_mode picks
    case Mode::kTracking:
      set_samples(plan, follow(start, horizon.headings));
      break;
    case Mode::kObserving:
      set_samples(plan, observing_yaws(input, horizon, seen, start, envelope));
      break;
    case Mode::kExploring:
      set_samples(plan, exploring_yaws(input, horizon, unseen.empty() ? active : unseen, start,
                                       envelope));
      break;
  }
  last_plan_ = plan;
  return plan;
}

}  // namespace mpcde::yaw_planner
