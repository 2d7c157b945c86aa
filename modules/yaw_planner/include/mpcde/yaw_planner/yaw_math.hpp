// Yaw arithmetic on the circle. Every yaw the planner publishes lies in (-pi, pi] (yaw_plan_t),
// wrapped exactly as the flight bridge wraps when it interpolates the plan.
#pragma once

#include "mpcde/geometry/angles.hpp"

namespace mpcde::yaw_planner {

using geometry::wrap_angle;

// The signed turn from FROM to TO the short way round, in (-pi, pi].
inline double yaw_difference(double to, double from) { return wrap_angle(to - from); }

// One rate-limited step from FROM towards TO: at most MAX_STEP (rad) the short way round.
double step_towards(double from, double to, double max_step);

}  // namespace mpcde::yaw_planner
