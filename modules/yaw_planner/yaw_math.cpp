#include "mpcde/yaw_planner/yaw_math.hpp"


#include <algorithm>

namespace mpcde::yaw_planner {

double step_towards(double from, double to, double max_step) {
  return wrap_angle(from + std::clamp(yaw_difference(to, from), -max_step, max_step));
}

}  // namespace mpcde::yaw_planner
