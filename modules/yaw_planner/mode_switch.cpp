#include "mpcde/yaw_planner/mode_switch.hpp"

namespace mpcde::yaw_planner {

bool MarginSwitch::update(double margin_s) {
  if (margin_s >= threshold_s_ + band_s_) {
    generous_ = true;
  } else if (!(margin_s > threshold_s_)) {
    generous_ = false;
  }
  return generous_;
}

Mode choose_mode(const ModeRules& rules, const ModeSituation& situation) {
  if (situation.force_tracking || rules.kind == PlannerKind::kHeading) return Mode::kTracking;
  if (rules.kind == PlannerKind::kZhou) return Mode::kExploring;
  const bool may_look_away = situation.margin_generous || !rules.enable_tracking;
  if (!may_look_away) return Mode::kTracking;
  // Alg. 1 lines 5-9; an empty active set is explored, not observed (paper reading R5).
  const bool all_seen =
      situation.active_neighbours > 0 && situation.seen_neighbours == situation.active_neighbours;
  if (all_seen && rules.enable_observing) return Mode::kObserving;
  if (rules.enable_exploring) return Mode::kExploring;
  return Mode::kTracking;
}

}  // namespace mpcde::yaw_planner
