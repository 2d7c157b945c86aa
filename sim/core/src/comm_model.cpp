#include "mpcde/sim/comm_model.hpp"

#include "mpcde/runtime/messages.hpp"

#include <cmath>

namespace mpcde::sim {

CommRule::CommRule(CommSpec spec, double hfov_deg, double vfov_deg)
    : spec_(spec),
      tan_half_h_(std::tan(hfov_deg * M_PI / 360.0)),
      tan_half_v_(std::tan(vfov_deg * M_PI / 360.0)) {}

bool CommRule::in_field_of_view(const Eigen::Vector3d& point, const Eigen::Isometry3d& camera,
                                double range_m) const {
  const Eigen::Vector3d c = camera.inverse() * point;  // optical frame: z forward
  if (c.z() <= 0 || c.norm() > range_m) return false;
  return std::abs(c.x()) <= c.z() * tan_half_h_ && std::abs(c.y()) <= c.z() * tan_half_v_;
}

std::optional<int64_t> CommRule::delivery_utime(int64_t send_utime,
                                                const Eigen::Vector3d& sender_position,
                                                const Eigen::Isometry3d& receiver_camera,
                                                const World& world) const {
  const int64_t delay = seconds_to_utime(spec_.delay_s);
  switch (spec_.model) {
    case CommModel::kDenied:
      return std::nullopt;
    case CommModel::kIdeal:
      return send_utime;
    case CommModel::kDelayed:
      return send_utime + delay;
    case CommModel::kFov:
      if (!in_field_of_view(sender_position, receiver_camera, spec_.range_m)) return std::nullopt;
      if (!world.segment_clear(receiver_camera.translation(), sender_position, 0.0)) {
        return std::nullopt;
      }
      return send_utime + delay;
  }
  return std::nullopt;
}

}  // namespace mpcde::sim
