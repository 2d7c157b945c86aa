// Which broadcast trajectories reach which drone, and when. Only the baselines use anything but
// `denied`, the default, under which nothing crosses from one drone's bus to another's.
#pragma once

#include "mpcde/sim/camera.hpp"
#include "mpcde/sim/scenario.hpp"
#include "mpcde/sim/world.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>

namespace mpcde::sim {

class CommRule {
 public:
  CommRule(CommSpec spec, double hfov_deg, double vfov_deg);

  // The time at which a message sent at SEND_UTIME by a drone at SENDER_POSITION reaches a
  // receiver whose camera is at RECEIVER_CAMERA (optical frame -> W), or nullopt if it never does.
  // fov: only while the sender is inside the receiver's field of view, within range_m and in line
  // of sight; delayed: always, after delay_s; ideal: always, at once; denied: never.
  std::optional<int64_t> delivery_utime(int64_t send_utime, const Eigen::Vector3d& sender_position,
                                        const Eigen::Isometry3d& receiver_camera,
                                        const World& world) const;

  // Whether POINT lies inside the field of view of CAMERA within RANGE_M (no occlusion test).
  bool in_field_of_view(const Eigen::Vector3d& point, const Eigen::Isometry3d& camera,
                        double range_m) const;

 private:
  CommSpec spec_;
  double tan_half_h_, tan_half_v_;
};

}  // namespace mpcde::sim
