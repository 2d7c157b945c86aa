// The onboard camera as the modules assume it: its field of view and how far it sees a neighbour.
// One home for these figures (the simulator's camera of every committed scenario); a module that
// reasons about what the camera saw declares them as its parameters from here.
#pragma once

#include <Eigen/Geometry>

#include <cmath>

namespace mpcde::geometry {

struct CameraModel {
  double horizontal_fov_rad = 85 * M_PI / 180;
  double vertical_fov_rad = 58 * M_PI / 180;
  double range_m = 5.0;  // m, farther neighbours are not detected
};

// The optical frame C in the body frame B (p_B = R_BC p_C): the camera looks along body x, image
// x to body -y, image y to body -z (z_C = x_B, x_C = -y_B, y_C = -z_B).
inline Eigen::Matrix3d body_to_optical_rotation() {
  Eigen::Matrix3d r;
  r << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return r;
}

// Whether POINT (in W) lies in the view of a camera at OPTICAL_TO_WORLD (optical frame: x right,
// y down, z forward), within the range and at least EDGE_MARGIN_RAD inside every edge of the
// field of view (occlusion aside).
inline bool in_camera_view(const CameraModel& camera, const Eigen::Isometry3d& optical_to_world,
                           const Eigen::Vector3d& point, double edge_margin_rad) {
  const Eigen::Vector3d p = optical_to_world.inverse() * point;
  if (!(p.z() > 0) || p.norm() > camera.range_m) return false;
  return std::abs(std::atan2(p.x(), p.z())) <= camera.horizontal_fov_rad / 2 - edge_margin_rad &&
         std::abs(std::atan2(p.y(), p.z())) <= camera.vertical_fov_rad / 2 - edge_margin_rad;
}

}  // namespace mpcde::geometry
