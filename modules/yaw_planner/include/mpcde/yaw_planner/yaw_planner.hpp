// The yaw planner of paper Alg. 1, pure (no I/O): each cycle it evaluates the safety margin
// along the trajectory being flown, picks the mode and plans the yaw over the horizon, n steps of
// t_psi, within the yaw-rate limit:
//   tracking  - the trajectory's heading (held while slow), or glances within tight_glance_rad
//               of it where Alg. 1 would otherwise explore or observe;
//   observing - the distance-weighted circular mean of the seen neighbours' bearings (Eq. 6);
//   exploring - the best path through the yaw lattice for coverage (Eq. 3) and the visibility of
//               the neighbours not seen within t_hold, or of all if every one was (Eq. 4).
//   watching  - not in the paper: where the margin would hold the camera to the heading, a look
//               at a tracked neighbour lost from view that could be within C_s soon, else at the
//               bearing that has gone unseen longest against how fast a neighbour could come
//               from it (BearingWatch), when an unseen neighbour there could be within C_s in
//               less than the lead, sooner than any neighbour in view, and the look fits.
// It also says when to ask the trajectory optimiser to replan (Alg. 1 line 13).
#pragma once

#include "mpcde/yaw_planner/bearing_watch.hpp"
#include "mpcde/yaw_planner/coverage.hpp"
#include "mpcde/yaw_planner/mode_switch.hpp"
#include "mpcde/neighbour_prediction/neighbour_predictor.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"
#include "mpcde/yaw_planner/safety_margin.hpp"
#include "mpcde/yaw_planner/visibility.hpp"

#include "mpcde/local_map/local_map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::yaw_planner {

// The edge reward R = alpha E_m + beta V_m + gamma H, each term in [0, 1].
struct RewardWeights {
  double exploration = 0.6;  // alpha (Table II)
  double visibility = 0.4;   // beta (Table II)
  // gamma: facing the trajectory's heading. Not in the paper: it breaks the ties where nothing
  // is to be gained, so that the camera then drifts back to the way ahead instead of anywhere.
  double heading = 0.05;
};

struct PlannerParams {
  ModeRules rules;
  double max_yaw_rate_rad_s = 2.0;  // Table II
  double step_s = 0.1;            // t_psi (Table II)
  int horizon_steps = 12;         // n (Table II)
  int candidate_yaws = 64;        // m (paper reading R10)
  double switch_epsilon = 1.2;    // epsilon of Eq. 2
  double hysteresis_s = 0.1;      // the band above tau_t (paper reading R6)
  SafetyParams safety;
  RewardWeights weights;
  CameraModel camera;
  CoverageParams coverage;
  double hold_time_s = 0.6;            // t_hold (Table II)
  double swarm_clearance_m = 0.7;      // C_s (Table II)
  double distance_epsilon_m = 0.1;     // epsilon of Eqs. 4 and 6
  double heading_min_speed_mps = 0.2;  // slower, the heading is held
  // Not in the paper: under a tight margin the camera may still explore or observe within this
  // angle (rad) of the heading, less than half the field of view so that the way ahead stays in
  // the image. 0: the paper's tracking, the heading alone.
  double tight_glance_rad = 0;
  WatchParams watch;

  // tau_t = epsilon pi / yaw_rate_max (Eq. 2): 1.885 s by default.
  double switching_threshold_s() const;
  double max_step_rad() const { return max_yaw_rate_rad_s * step_s; }
};

// What one cycle plans with. The pointers may be null (none, or too old to use); what they point
// to must outlive the call.
struct PlannerInput {
  int64_t now_utime = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, in W, from odometry
  double measured_yaw = 0;                             // rad, odometry's heading of body x
  const local_map::LocalMap* map = nullptr;
  const trajectory::PolynomialTrajectory* trajectory = nullptr;
  const neighbour_prediction::NeighbourPredictor* neighbours = nullptr;
  // m/s, v_max of Eq. 1: the mission's speed limit. 0 (no mission yet): no margin, as without a
  // map.
  double speed_limit_mps = 0;
  bool force_tracking = false;  // input the planner cannot trust: fly the heading
};

struct YawPlan {
  int64_t start_utime = 0;
  double step_s = 0.1;
  std::vector<double> yaw;       // rad, in (-pi, pi]; n + 1 samples from start_utime
  std::vector<double> yaw_rate;  // rad/s; sample k's is the rate to sample k + 1, the last 0
  Mode mode = Mode::kTracking;
  double safety_margin_s = 0;    // S(0)
  double safe_time_s = 0;        // tau_s
  double decision_margin_s = 0;  // what the margin switch compared (SafetyProfile)
  int8_t replan_reasons = 0;     // replan_request_t REASON_ bits; 0: no request
  double nearest_neighbour_m = std::numeric_limits<double>::infinity();

  // The yaw at UTIME, interpolated the short way round as the flight bridge does; nullopt
  // outside the plan's horizon.
  std::optional<double> yaw_at(int64_t utime) const;
};

class YawPlanner {
 public:
  // Throws std::invalid_argument on inconsistent parameters.
  explicit YawPlanner(PlannerParams params);

  // One cycle. The plan starts at the yaw the previous plan commands now (so that the command is
  // continuous), or at the measured yaw when there is none.
  YawPlan plan(const PlannerInput& input);

  // The flight's limits, from its mission: yaw_rate_max (rad/s; tau_t of Eq. 2 follows it) and
  // C_s (m). The hysteresis and the views are kept. Throws std::invalid_argument unless both are
  // positive and finite. Returns a warning, "" if none: a limit under which the lattice's finest
  // turn (2 pi / candidate_yaws per step) does not fit, so that exploring and observing cannot
  // turn (tracking still does).
  std::string set_limits(double max_yaw_rate_rad_s, double swarm_clearance_m);

  const PlannerParams& params() const { return params_; }

 private:
  // The trajectory over the horizon, i = 0..n: positions and headings (held while slow).
  struct Horizon {
    std::vector<Eigen::Vector3d> positions;
    std::vector<double> headings;
  };
  Horizon sample_horizon(const trajectory::PolynomialTrajectory& trajectory, int64_t now,
                         double start_yaw) const;
  // From START, each step turning towards TARGETS[i] (i = 1..n) within the rate limit.
  std::vector<double> follow(double start, const std::vector<double>& targets) const;
  // Observing and exploring keep within ENVELOPE (rad) of the heading at every step (pi: free).
  std::vector<double> observing_yaws(const PlannerInput& input, const Horizon& horizon,
                                     const std::vector<std::size_t>& seen, double start,
                                     double envelope) const;
  // The bearing the watch looks at this cycle, if any: the tracked neighbour lost from view
  // (in UNSEEN) that could soonest be within C_s, if it could within watch.known_lead_s; else
  // the empty bearing with the least time left below the lead (BearingWatch), if that is sooner
  // than any neighbour in view (SEEN_NOW) could be within C_s.
  // A look turns at most REACH (rad) off the heading.
  std::optional<double> watch_bearing(const PlannerInput& input, const Horizon& horizon,
                                      const std::vector<std::size_t>& seen_now,
                                      const std::vector<std::size_t>& unseen, double start,
                                      double reach) const;
  // How far off the heading a look may turn with DECISION_MARGIN_S (s) of confirmed way left:
  // watch.max_offset_rad, or with watch.bound_by_margin no farther past the angle that keeps
  // the way ahead in the image than the camera can turn out and back, with the dwell, in the
  // margin.
  double watch_reach(double decision_margin_s) const;
  // Towards the view of BEARING at every step, within REACH of the heading.
  std::vector<double> watching_yaws(const Horizon& horizon, double bearing, double start,
                                    double reach) const;
  std::vector<double> exploring_yaws(const PlannerInput& input, const Horizon& horizon,
                                     const std::vector<std::size_t>& targets, double start,
                                     double envelope);
  // The sightings of the neighbours TARGETS from the horizon's step I.
  std::vector<Sighting> sightings(const PlannerInput& input, const Horizon& horizon, int i,
                                  const std::vector<std::size_t>& targets) const;
  void set_samples(YawPlan& plan, std::vector<double> yaws) const;

  PlannerParams params_;
  MarginSwitch margin_switch_;
  CoverageEstimator coverage_;
  BearingWatch watch_;
  std::optional<YawPlan> last_plan_;
};

}  // namespace mpcde::yaw_planner
