// Angles on the circle, one convention for every part of mpcde: a wrapped angle lies in
// (-pi, pi], as yaw_plan_t's yaws do.
#pragma once

#include <cmath>

namespace mpcde::geometry {

inline constexpr double kDegree = M_PI / 180;  // rad: parameters in degrees multiply by this

// ANGLE (rad) wrapped to (-pi, pi].
inline double wrap_angle(double angle) {
  angle = std::fmod(angle + M_PI, 2 * M_PI);
  if (angle <= 0) angle += 2 * M_PI;
  return angle - M_PI;
}

}  // namespace mpcde::geometry
