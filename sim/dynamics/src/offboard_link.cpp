#include "mpcde/sim/offboard_link.hpp"

namespace mpcde::sim {

void OffboardLink::receive(const Setpoint& setpoint, int64_t stamp_utime) {
  setpoint_ = setpoint;
  stamp_utime_ = stamp_utime;
  holding_ = false;
}

const Setpoint& OffboardLink::command(int64_t now, const Eigen::Vector3d& position, double yaw) {
  if (!holding_ && now - stamp_utime_ > loss_us_) {
    holding_ = true;
    setpoint_ = Setpoint{};
    setpoint_.position = position;
    setpoint_.yaw = yaw;
  }
  return setpoint_;
}

}  // namespace mpcde::sim
