// The autopilot's side of offboard control: what the vehicle flies from a stream of setpoints.
// Like PX4 in offboard mode (COM_OF_LOSS_T, 1 s by default), a stream whose newest setpoint is
// older than the loss time is lost, and the vehicle holds where it is on its own until setpoints
// come again. Pure: no I/O.
#pragma once

#include "mpcde/sim/controller.hpp"

#include <cstdint>

namespace mpcde::sim {

class OffboardLink {
 public:
  // INITIAL is flown until the first setpoint (stamped 0).
  explicit OffboardLink(const Setpoint& initial, int64_t loss_us = 1000000)
      : setpoint_(initial), loss_us_(loss_us) {}

  // A setpoint stamped STAMP_UTIME: flown from now on.
  void receive(const Setpoint& setpoint, int64_t stamp_utime);
  // What the vehicle flies at NOW, at POSITION with YAW: the newest setpoint, or, once the stream
  // is lost, a hold at rest where the vehicle was when it was lost.
  const Setpoint& command(int64_t now, const Eigen::Vector3d& position, double yaw);
  bool holding() const { return holding_; }
  int64_t stamp_utime() const { return stamp_utime_; }

 private:
  Setpoint setpoint_;
  int64_t loss_us_;
  int64_t stamp_utime_ = 0;
  bool holding_ = false;
};

}  // namespace mpcde::sim
