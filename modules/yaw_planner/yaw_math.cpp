#include "mpcde/yaw_planner/yaw_math.hpp"

#include "mpcde/flight_bridge/setpoint_generator.hpp"

#include <algorithm>

namespace mpcde::yaw_planner {

double wrap_yaw(double angle) { return flight_bridge::wrap_angle(angle); }

double step_towards(double from, double to, double max_step) {
  return wrap_yaw(from + std::clamp(yaw_difference(to, from), -max_step, max_step));
}

}  // namespace mpcde::yaw_planner
