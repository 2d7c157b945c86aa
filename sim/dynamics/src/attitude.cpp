#include "mpcde/sim/attitude.hpp"

#include <cmath>

namespace mpcde::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kEps = 1e-9;

}  // namespace

double yaw_of(const Eigen::Quaterniond& attitude) {
  const Eigen::Matrix3d r = attitude.toRotationMatrix();
  if (std::hypot(r(0, 0), r(1, 0)) > kEps) return std::atan2(r(1, 0), r(0, 0));
  return wrap_angle(std::atan2(r(1, 1), r(0, 1)) - kPi / 2);
}

double tilt_of(const Eigen::Quaterniond& attitude) {
  const Eigen::Vector3d z = attitude * Eigen::Vector3d::UnitZ();
  return std::atan2(std::hypot(z.x(), z.y()), z.z());
}

Eigen::Quaterniond attitude_from(const Eigen::Vector3d& z_body, double yaw_rad) {
  const Eigen::Vector3d z = z_body.normalized();
  const Eigen::Vector3d x_c(std::cos(yaw_rad), std::sin(yaw_rad), 0);
  const Eigen::Vector3d y_c(-std::sin(yaw_rad), std::cos(yaw_rad), 0);
  // Body x is perpendicular to y_C (so it lies in the vertical plane through x_C) and points
  // along +x_C; the cross product flips sign for an inverted thrust axis, hence the two orders.
  Eigen::Vector3d x = z.z() >= 0 ? y_c.cross(z) : z.cross(y_c);
  const double n = x.norm();
  // z along +-y_C leaves the plane undefined; x_C itself is then perpendicular to z.
  x = n > kEps ? Eigen::Vector3d(x / n) : x_c;
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Eigen::Quaterniond(r);
}

}  // namespace mpcde::sim
