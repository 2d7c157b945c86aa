#include "mpcde/runtime/messages.hpp"

#include <cmath>

namespace mpcde {

Eigen::Isometry3d to_isometry(const pose_t& pose) {
  Eigen::Quaterniond q(pose.orientation[0], pose.orientation[1], pose.orientation[2],
                       pose.orientation[3]);
  q.normalize();
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = q.toRotationMatrix();
  t.translation() = Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]);
  return t;
}

pose_t make_pose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation) {
  pose_t pose;
  const Eigen::Quaterniond q = orientation.normalized();
  for (int i = 0; i < 3; ++i) pose.position[i] = position[i];
  pose.orientation[0] = q.w();
  pose.orientation[1] = q.x();
  pose.orientation[2] = q.y();
  pose.orientation[3] = q.z();
  return pose;
}

pose_t to_pose(const Eigen::Isometry3d& transform) {
  return make_pose(transform.translation(), Eigen::Quaterniond(transform.linear()));
}

bool is_finite(const pose_t& pose) {
  for (double v : pose.position) {
    if (!std::isfinite(v)) return false;
  }
  for (double v : pose.orientation) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

double yaw_of(const pose_t& pose) {
  const Eigen::Vector3d x = to_isometry(pose).linear().col(0);
  return std::atan2(x.y(), x.x());
}

double quaternion_norm_error(const pose_t& pose) {
  double sq = 0;
  for (double v : pose.orientation) sq += v * v;
  return std::sqrt(sq) - 1.0;
}

bool is_usable_pose(const pose_t& pose) {
  return is_finite(pose) && std::abs(quaternion_norm_error(pose)) <= 1e-2;
}

}  // namespace mpcde
