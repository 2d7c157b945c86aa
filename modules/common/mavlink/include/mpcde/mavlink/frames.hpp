// mpcde's frames and PX4's. mpcde's world W is x forward, y left, z up and a body B is
// forward-left-up; PX4's local frame is NED (x north, y east, z down) and its body FRD. W is
// taken as north-west-up over the vehicle's local origin (docs/decisions.md): each pair of frames
// differs by a half turn about x, so a vector maps by diag(1, -1, -1) both ways.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mpcde::mavlink {

// A vector in W as in NED, and back (the same map: it is its own inverse).
Eigen::Vector3d ned_from_world(const Eigen::Vector3d& w);
Eigen::Vector3d world_from_ned(const Eigen::Vector3d& ned);
// A body rate or vector in B (forward-left-up) as in FRD, and back.
Eigen::Vector3d frd_from_flu(const Eigen::Vector3d& b);
Eigen::Vector3d flu_from_frd(const Eigen::Vector3d& frd);
// The attitude FRD -> NED of the attitude B -> W, and back.
Eigen::Quaterniond ned_frd_from_world_body(const Eigen::Quaterniond& q_world_body);
Eigen::Quaterniond world_body_from_ned_frd(const Eigen::Quaterniond& q_ned_frd);
// Heading: W's yaw is about z up from x, NED's about z down from north: the sign flips.
double ned_yaw_from_world(double yaw_world);
double world_yaw_from_ned(double yaw_ned);
// A 3x3 covariance of a W vector as one of the NED vector, and back (C' = R C R^T).
Eigen::Matrix3d ned_covariance_from_world(const Eigen::Matrix3d& c);
Eigen::Matrix3d world_covariance_from_ned(const Eigen::Matrix3d& c);

}  // namespace mpcde::mavlink
