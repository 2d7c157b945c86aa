// The mode logic of paper Alg. 1: the hysteresis on the safety margin (Sec. IV-A, paper reading R6) and
// the choice among tracking, exploring and observing, with the ablations and baselines.
#pragma once

#include "mpcde/yaw_plan_t.hpp"

#include <cstdint>

namespace mpcde::yaw_planner {

enum class Mode : int8_t {
  kTracking = yaw_plan_t::MODE_TRACKING,    // camera along the trajectory's heading
  kExploring = yaw_plan_t::MODE_EXPLORING,  // yaw lattice for coverage and visibility
  kObserving = yaw_plan_t::MODE_OBSERVING,  // camera towards the seen neighbours
  kWatching = yaw_plan_t::MODE_WATCHING,    // camera at a bearing unseen for too long
};

// Which yaw planner flies: the paper's, Zhou et al.'s information gain alone (RAPTOR/FUEL, no
// safety metric), or the camera locked to the heading.
enum class PlannerKind { kMpcde, kZhou, kHeading };

// The margin switch: at or above threshold + band the camera may look away, at or below the
// threshold it may not, in between it keeps its state (so a margin oscillating around the
// threshold does not make the modes chatter). It starts tight.
class MarginSwitch {
 public:
  MarginSwitch(double threshold_s, double band_s) : threshold_s_(threshold_s), band_s_(band_s) {}

  // Returns whether the margin now allows looking away; NaN counts as tight.
  bool update(double margin_s);
  bool generous() const { return generous_; }
  void set_threshold(double threshold_s) { threshold_s_ = threshold_s; }  // the state is kept

 private:
  double threshold_s_, band_s_;
  bool generous_ = false;
};

struct ModeRules {
  PlannerKind kind = PlannerKind::kMpcde;
  // The paper's ablations: a disabled mode is never chosen. Without tracking the camera is never
  // forced back to the heading by the margin (tracking stays the fallback when neither of the
  // others applies).
  bool enable_exploring = true;
  bool enable_observing = true;
  bool enable_tracking = true;
  // Not in the paper: where the margin holds the camera to the heading, look at the bearings
  // from which an unseen neighbour could be near (BearingWatch); mpcde only. Off here, the
  // paper's rule; the module turns it on.
  bool enable_watching = false;
};

struct ModeSituation {
  bool margin_generous = false;  // MarginSwitch::generous()
  int active_neighbours = 0;     // |A|: confirmed tracks
  int seen_neighbours = 0;       // |V|: of those, seen within t_hold
  bool force_tracking = false;   // input the planner cannot trust
};

Mode choose_mode(const ModeRules& rules, const ModeSituation& situation);

}  // namespace mpcde::yaw_planner
