// Attitude conventions shared by the quadrotor model and the tracking controller.
// W: x, y horizontal, z up. B: x forward, y left, z up (the thrust axis).
// Yaw is the heading of body x about W's z; tilt is the angle between z_B and W's z.
#pragma once

#include "mpcde/geometry/angles.hpp"

#include <Eigen/Geometry>

namespace mpcde::sim {

using geometry::wrap_angle;  // to (-pi, pi]

// Heading of body x in W's horizontal plane (rad, [-pi, pi]). Where body x is vertical it has
// no heading, and the heading of body y less a quarter turn is used.
double yaw_of(const Eigen::Quaterniond& attitude);

// Angle between z_B and W's z (rad, [0, pi]).
double tilt_of(const Eigen::Quaterniond& attitude);

// The attitude with thrust axis Z_BODY (in W, any length > 0) and yaw YAW: body x is put in the
// vertical plane through the heading, so yaw_of() of the result is YAW at every tilt except
// exactly 90 degrees, where the heading of body x is undefined.
Eigen::Quaterniond attitude_from(const Eigen::Vector3d& z_body, double yaw_rad);

}  // namespace mpcde::sim
