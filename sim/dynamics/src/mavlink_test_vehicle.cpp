#include "mpcde/sim/mavlink_test_vehicle.hpp"

#include "mpcde/mavlink/frames.hpp"

#include <cmath>

namespace mpcde::sim {
namespace {

namespace mv = mavlink;
int64_t us(double s) { return int64_t(std::llround(s * 1e6)); }

}  // namespace

MavlinkTestVehicle::MavlinkTestVehicle(TestVehicleParams params, const Eigen::Vector3d& ground_position, double yaw)
    : params_(params),
      battery_percent_(params.battery_start_percent),
      position_(ground_position),
      yaw_(yaw),
      ground_z_(ground_position.z()) {
  hold_.position = ground_position;
  hold_.yaw = yaw;
}

void MavlinkTestVehicle::say(uint8_t severity, const std::string& text) {
  mv::StatusText t;
  t.severity = severity;
  t.set_text(text);
  pending_.push_back(t);
  events_.push_back(text);
}

std::vector<std::string> MavlinkTestVehicle::take_events() {
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

uint32_t MavlinkTestVehicle::custom_mode() const {
  using namespace mv::px4_mode;
  switch (mode_) {
    case Mode::kOffboard: return mv::px4_mode::custom_mode(kMainOffboard);
    case Mode::kLand: return mv::px4_mode::custom_mode(kMainAuto, kAutoLand);
    case Mode::kHold: break;
  }
  return mv::px4_mode::custom_mode(kMainAuto, kAutoLoiter);
}

bool MavlinkTestVehicle::stream_alive(int64_t now) const {
  if (setpoint_times_.empty() || now - setpoint_times_.back() > us(params_.offboard_loss_s)) return false;
  // Faster than the minimum rate over the last second: more than rate x 1 s setpoints in it.
  int recent = 0;
  for (int64_t t : setpoint_times_) recent += now - t <= us(1.0);
  return recent > params_.offboard_min_rate_hz;
}

void MavlinkTestVehicle::enter(Mode m, int64_t) {
  if (m == mode_) return;
  mode_ = m;
  if (m != Mode::kOffboard) {
    hold_.position = position_;
    hold_.velocity = hold_.acceleration = Eigen::Vector3d::Zero();
    hold_.yaw = yaw_;
    hold_.yaw_rate = 0;
  }
}

uint8_t MavlinkTestVehicle::answer(int64_t now, const mv::CommandLong& c) {
  switch (c.command) {
    case mv::mav_cmd::kDoSetMode: {
      const auto main = uint8_t(std::lround(c.param2));
      if (!(uint32_t(std::lround(c.param1)) & mv::mav_mode_flag::kCustomModeEnabled)) return mv::mav_result::kDenied;
      if (main == mv::px4_mode::kMainOffboard) {
        if (!stream_alive(now)) {
          say(mv::mav_severity::kCritical, "Switching to Offboard is currently not possible: no setpoint stream");
          return mv::mav_result::kDenied;
        }
        enter(Mode::kOffboard, now);
        return mv::mav_result::kAccepted;
      }
      if (main == mv::px4_mode::kMainAuto && uint8_t(std::lround(c.param3)) == mv::px4_mode::kAutoLoiter) {
        enter(Mode::kHold, now);
        return mv::mav_result::kAccepted;
      }
      return mv::mav_result::kUnsupported;
    }
    case mv::mav_cmd::kComponentArmDisarm:
      if (c.param1 > 0.5f) {
        if (armed_) return mv::mav_result::kAccepted;
        if (battery_percent_ < params_.arm_min_battery_percent) {
          say(mv::mav_severity::kCritical, "Arming denied: low battery");
          return mv::mav_result::kDenied;
        }
        if (!has_estimate_) {
          say(mv::mav_severity::kCritical, "Arming denied: no position estimate");
          return mv::mav_result::kDenied;
        }
        if (mode_ == Mode::kOffboard && !stream_alive(now)) {
          say(mv::mav_severity::kCritical, "Arming denied: offboard without a setpoint stream");
          return mv::mav_result::kDenied;
        }
        armed_ = true;
        touchdown_utime_ = -1;
        say(mv::mav_severity::kInfo, "Armed");
        return mv::mav_result::kAccepted;
      }
      if (!on_ground_) return mv::mav_result::kDenied;  // no disarming in the air (no force flag)
      armed_ = false;
      return mv::mav_result::kAccepted;
    case mv::mav_cmd::kNavLand:
      if (!armed_) return mv::mav_result::kDenied;
      enter(Mode::kLand, now);
      say(mv::mav_severity::kInfo, "Landing");
      return mv::mav_result::kAccepted;
    default:
      return mv::mav_result::kUnsupported;
  }
}

void MavlinkTestVehicle::receive(int64_t now, const mv::Message& msg, std::vector<mv::Message>& replies) {
  if (const auto* sp = std::get_if<mv::SetPositionTargetLocalNed>(&msg)) {
    if (sp->target_system != params_.system_id || sp->coordinate_frame != mv::mav_frame::kLocalNed) return;
    const Eigen::Vector3f p(sp->x, sp->y, sp->z), v(sp->vx, sp->vy, sp->vz), a(sp->afx, sp->afy, sp->afz);
    if (!p.allFinite() || !v.allFinite() || !a.allFinite() || !std::isfinite(sp->yaw) || !std::isfinite(sp->yaw_rate)) {
      return;  // PX4 ignores a setpoint it cannot fly
    }
    setpoint::Setpoint s;
    const uint16_t mask = sp->type_mask;
    s.position = mask & mv::type_mask::kIgnorePosition ? position_ : mv::world_from_ned(p.cast<double>());
    if (!(mask & mv::type_mask::kIgnoreVelocity)) s.velocity = mv::world_from_ned(v.cast<double>());
    if (!(mask & mv::type_mask::kIgnoreAcceleration)) s.acceleration = mv::world_from_ned(a.cast<double>());
    s.yaw = mask & mv::type_mask::kIgnoreYaw ? yaw_ : mv::world_yaw_from_ned(sp->yaw);
    if (!(mask & mv::type_mask::kIgnoreYawRate)) s.yaw_rate = -sp->yaw_rate;
    s.mode = setpoint::Mode::kTrack;
    offboard_ = s;
    setpoint_times_.push_back(now);
    while (!setpoint_times_.empty() && now - setpoint_times_.front() > us(1.0)) setpoint_times_.pop_front();
  } else if (const auto* c = std::get_if<mv::CommandLong>(&msg)) {
    if (c->target_system != params_.system_id) return;
    mv::CommandAck ack;
    ack.command = c->command;
    ack.result = answer(now, *c);
    replies.push_back(ack);
  }
}

setpoint::Setpoint MavlinkTestVehicle::command(int64_t now, const Eigen::Vector3d& position, double yaw,
                                                double vertical_speed) {
  const double dt = last_utime_ < 0 ? 0 : double(now - last_utime_) / 1e6;
  last_utime_ = now;
  position_ = position;
  yaw_ = yaw;
  if (armed_) battery_percent_ = std::max(0.0, battery_percent_ - params_.battery_drain_percent_per_s * dt);
  if (mode_ == Mode::kOffboard && !stream_alive(now)) {
    say(mv::mav_severity::kCritical, "Offboard lost: holding");
    enter(Mode::kHold, now);
  }
  if (!armed_) {
    hold_.position = position;
    return hold_;
  }
  // Airborne once it climbs; down when it comes to the ground slowly, in any mode (PX4's land
  // detector), and disarmed after disarm_after_land_s there.
  constexpr double kTouchdownM = 0.03;
  if (on_ground_ && vertical_speed > 0.1) {
    on_ground_ = false;
    touchdown_utime_ = -1;
  }
  if (!on_ground_ && position.z() <= ground_z_ + kTouchdownM && std::abs(vertical_speed) < 0.2) {
    on_ground_ = true;
    touchdown_utime_ = now;
  }
  setpoint::Setpoint sp = mode_ == Mode::kOffboard ? *offboard_ : hold_;
  if (mode_ == Mode::kLand) {
    // Down at the land speed, slowing over the last metre as PX4 does near the ground.
    const double speed = std::min(params_.land_speed_mps, std::max(0.1, position.z() - ground_z_));
    sp.position = hold_.position;
    sp.position.z() = position.z() - 0.3 * speed;
    sp.velocity = Eigen::Vector3d(0, 0, -speed);
  }
  // The ground: nothing is flown into it (the simulated world has no floor to stop the vehicle).
  if (sp.position.z() <= ground_z_) {
    sp.position.z() = ground_z_;
    sp.velocity.z() = std::max(0.0, sp.velocity.z());
    sp.acceleration.z() = std::max(0.0, sp.acceleration.z());
  }
  if (touchdown_utime_ >= 0 && now - touchdown_utime_ >= us(params_.disarm_after_land_s)) {
    armed_ = false;
    touchdown_utime_ = -1;
    enter(Mode::kHold, now);
    say(mv::mav_severity::kInfo, "Landing detected: disarmed");
  }
  return sp;
}

mv::Odometry MavlinkTestVehicle::odometry(const TestVehicleEstimate& e) {
  has_estimate_ = true;
  mv::Odometry o;
  o.time_usec = uint64_t(e.utime);
  const Eigen::Vector3d p = mv::ned_from_world(e.position);
  const Eigen::Quaterniond q = mv::ned_frd_from_world_body(e.attitude);
  const Eigen::Vector3d v_frd = q.conjugate() * mv::ned_from_world(e.velocity);
  const Eigen::Vector3d w = mv::frd_from_flu(e.angular_velocity);
  o.x = float(p.x()), o.y = float(p.y()), o.z = float(p.z());
  o.q = {float(q.w()), float(q.x()), float(q.y()), float(q.z())};
  o.vx = float(v_frd.x()), o.vy = float(v_frd.y()), o.vz = float(v_frd.z());
  o.rollspeed = float(w.x()), o.pitchspeed = float(w.y()), o.yawspeed = float(w.z());
  o.pose_covariance.fill(0);
  o.pose_covariance[0] = std::nanf("");  // unknown, as the specification allows
  o.velocity_covariance = o.pose_covariance;
  o.frame_id = mv::mav_frame::kLocalNed;
  o.child_frame_id = 12;  // MAV_FRAME_BODY_FRD
  o.estimator_type = mv::mav_estimator_type::kVio;
  return o;
}

std::vector<mv::Message> MavlinkTestVehicle::telemetry(int64_t now) {
  std::vector<mv::Message> out;
  out.swap(pending_);
  if (now < next_telemetry_utime_) return out;
  next_telemetry_utime_ = now + us(1.0 / params_.heartbeat_rate_hz);
  mv::Heartbeat hb;
  hb.type = mv::mav_type::kQuadrotor;
  hb.autopilot = mv::mav_autopilot::kPx4;
  hb.base_mode = mv::mav_mode_flag::kCustomModeEnabled | (armed_ ? mv::mav_mode_flag::kSafetyArmed : 0);
  hb.custom_mode = custom_mode();
  hb.system_status = armed_ ? mv::mav_state::kActive : mv::mav_state::kStandby;
  out.push_back(hb);
  mv::SysStatus status;
  status.battery_remaining = int8_t(std::lround(battery_percent_));
  status.voltage_battery = uint16_t(std::lround(14800 + 2000 * battery_percent_ / 100));
  out.push_back(status);
  mv::ExtendedSysState ext;
  ext.landed_state = on_ground_ ? mv::mav_landed_state::kOnGround : mv::mav_landed_state::kInAir;
  out.push_back(ext);
  return out;
}

}  // namespace mpcde::sim
