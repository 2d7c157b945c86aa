#include "mpcde/mavlink/frames.hpp"

#include <cmath>

namespace mpcde::mavlink {
namespace {

// The half turn about x that takes W to NED and B to FRD (and back).
const Eigen::Matrix3d& flip() {
  static const Eigen::Matrix3d r = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return r;
}

double wrap(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

Eigen::Vector3d ned_from_world(const Eigen::Vector3d& w) { return flip() * w; }
Eigen::Vector3d world_from_ned(const Eigen::Vector3d& ned) { return flip() * ned; }
Eigen::Vector3d frd_from_flu(const Eigen::Vector3d& b) { return flip() * b; }
Eigen::Vector3d flu_from_frd(const Eigen::Vector3d& frd) { return flip() * frd; }

// R_ned_frd = F R_w_b F, with F the flip on both sides.
Eigen::Quaterniond ned_frd_from_world_body(const Eigen::Quaterniond& q_world_body) {
  Eigen::Quaterniond q(flip() * q_world_body.normalized().toRotationMatrix() * flip());
  return q.normalized();
}

Eigen::Quaterniond world_body_from_ned_frd(const Eigen::Quaterniond& q_ned_frd) {
  return ned_frd_from_world_body(q_ned_frd);  // the same conjugation undoes itself
}

double ned_yaw_from_world(double yaw_world) { return wrap(-yaw_world); }
double world_yaw_from_ned(double yaw_ned) { return wrap(-yaw_ned); }

Eigen::Matrix3d ned_covariance_from_world(const Eigen::Matrix3d& c) { return flip() * c * flip().transpose(); }
Eigen::Matrix3d world_covariance_from_ned(const Eigen::Matrix3d& c) { return ned_covariance_from_world(c); }

}  // namespace mpcde::mavlink
