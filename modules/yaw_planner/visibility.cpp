#include "mpcde/yaw_planner/visibility.hpp"

#include "mpcde/yaw_planner/yaw_math.hpp"

#include <cmath>

namespace mpcde::yaw_planner {
namespace {

// A resultant shorter than this share of the total weight has no direction worth turning to.
constexpr double kMinResultantShare = 1e-6;

}  // namespace

Sighting sight(const CameraModel& camera, const Eigen::Vector3d& observer,
               const Eigen::Vector3d& target) {
  const Eigen::Vector3d offset = target - observer;
  const double horizontal = offset.head<2>().norm();
  Sighting s;
  s.bearing = std::atan2(offset.y(), offset.x());
  s.distance = offset.norm();
  s.in_range = s.distance <= camera.range_m &&
               std::abs(std::atan2(offset.z(), horizontal)) <= camera.vertical_fov_rad / 2;
  return s;
}

bool in_view(const CameraModel& camera, const Sighting& sighting, double yaw) {
  return sighting.in_range &&
         std::abs(yaw_difference(sighting.bearing, yaw)) <= camera.horizontal_fov_rad / 2;
}

double visibility_share(const CameraModel& camera, const std::vector<Sighting>& targets, double yaw,
                        double epsilon_m) {
  double seen = 0, total = 0;
  for (const Sighting& s : targets) {
    const double weight = 1 / (s.distance + epsilon_m);
    total += weight;
    if (in_view(camera, s, yaw)) seen += weight;
  }
  return total > 0 ? seen / total : 0.0;
}

std::optional<double> observing_yaw(const std::vector<Sighting>& targets, double epsilon_m) {
  double x = 0, y = 0, total = 0;
  for (const Sighting& s : targets) {
    const double weight = 1 / (s.distance + epsilon_m);
    x += weight * std::cos(s.bearing);
    y += weight * std::sin(s.bearing);
    total += weight;
  }
  if (!(std::hypot(x, y) > kMinResultantShare * total)) return std::nullopt;
  return wrap_angle(std::atan2(y, x));
}

}  // namespace mpcde::yaw_planner
