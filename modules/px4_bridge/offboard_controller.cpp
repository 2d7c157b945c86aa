#include "mpcde/px4_bridge/offboard_controller.hpp"

#include <cmath>
#include <sstream>

#include "mpcde/mavlink/frames.hpp"

namespace mpcde::px4_bridge {
namespace {

namespace mv = mavlink;
int64_t us(double seconds) {
  return int64_t(std::llround(seconds * 1e6));
}

bool finite(const Eigen::Vector3d& v) {
  return v.allFinite();
}

const char* result_name(uint8_t r) {
  switch (r) {
    case mv::mav_result::kAccepted: return "accepted";
    case mv::mav_result::kTemporarilyRejected: return "temporarily rejected";
    case mv::mav_result::kDenied: return "denied";
    case mv::mav_result::kUnsupported: return "unsupported";
    case mv::mav_result::kFailed: return "failed";
    case mv::mav_result::kInProgress: return "in progress";
    default: return "an unknown result";
  }
}

std::string seconds_text(int64_t utime) {
  std::ostringstream s;
  s.precision(2);
  s << std::fixed << double(utime) / 1e6 << " s";
  return s.str();
}

// The upper-triangle index of (row, col) in a 6x6 covariance stored as 21 values.
int upper_index(int row, int col) {
  return row * 6 - row * (row - 1) / 2 + (col - row);
}

}  // namespace

const char* state_name(State s) {
  switch (s) {
    case State::kWaitVehicle: return "wait_vehicle";
    case State::kStandby: return "standby";
    case State::kRequestOffboard: return "request_offboard";
    case State::kArming: return "arming";
    case State::kTakeoff: return "takeoff";
    case State::kFly: return "fly";
    case State::kHold: return "hold";
    case State::kLanding: return "landing";
    case State::kLanded: return "landed";
    case State::kRefused: return "refused";
    case State::kPilotControl: return "pilot_control";
    case State::kLinkLost: return "link_lost";
  }
  return "?";
}

std::optional<VehicleEstimate> estimate_from(const mv::Odometry& odom, std::string* why) {
  constexpr uint8_t kBodyFrd = 12, kLocalFrd = 20;
  if (odom.frame_id != mv::mav_frame::kLocalNed && odom.frame_id != kLocalFrd) {
    *why = "ODOMETRY in frame " + std::to_string(odom.frame_id) + ", not local NED";
    return std::nullopt;
  }
  if (odom.child_frame_id != kBodyFrd && odom.child_frame_id != mv::mav_frame::kLocalNed) {
    *why = "ODOMETRY velocity in frame " + std::to_string(odom.child_frame_id) +
           ", neither body FRD nor local NED";
    return std::nullopt;
  }
  const Eigen::Quaterniond q_nf(odom.q[0], odom.q[1], odom.q[2], odom.q[3]);
  if (!q_nf.coeffs().allFinite() || q_nf.norm() < 0.5) {
    *why = "ODOMETRY quaternion not a rotation";
    return std::nullopt;
  }
  VehicleEstimate e;
  e.utime = int64_t(odom.time_usec);
  e.position = mv::world_from_ned(Eigen::Vector3d(odom.x, odom.y, odom.z));
  const Eigen::Vector3d v(odom.vx, odom.vy, odom.vz);
  const Eigen::Quaterniond q = q_nf.normalized();
  e.velocity = mv::world_from_ned(odom.child_frame_id == kBodyFrd ? Eigen::Vector3d(q * v) : v);
  e.attitude = mv::world_body_from_ned_frd(q);
  e.angular_velocity = mv::flu_from_frd(Eigen::Vector3d(odom.rollspeed, odom.pitchspeed, odom.yawspeed));
  if (std::isfinite(odom.pose_covariance[0])) {
    Eigen::Matrix3d c;
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) c(r, k) = odom.pose_covariance[upper_index(std::min(r, k), std::max(r, k))];
    }
    if (c.allFinite()) e.position_covariance = mv::world_covariance_from_ned(c);
  }
  if (!finite(e.position) || !finite(e.velocity) || !finite(e.angular_velocity)) {
    *why = "ODOMETRY with a value not finite";
    return std::nullopt;
  }
  return e;
}

std::optional<VehicleEstimate> estimate_from(const mv::LocalPositionNed& p, const mv::AttitudeQuaternion& a,
                                             std::string* why) {
  mv::Odometry odom;
  odom.time_usec = uint64_t(p.time_boot_ms) * 1000;
  odom.x = p.x, odom.y = p.y, odom.z = p.z;
  odom.vx = p.vx, odom.vy = p.vy, odom.vz = p.vz;
  odom.q = {a.q1, a.q2, a.q3, a.q4};
  odom.rollspeed = a.rollspeed, odom.pitchspeed = a.pitchspeed, odom.yawspeed = a.yawspeed;
  odom.pose_covariance[0] = std::nanf("");  // unknown
  odom.frame_id = mv::mav_frame::kLocalNed;
  odom.child_frame_id = mv::mav_frame::kLocalNed;  // LOCAL_POSITION_NED's velocity is in NED
  return estimate_from(odom, why);
}

mv::SetPositionTargetLocalNed setpoint_message(const setpoint::Setpoint& sp, int64_t utime,
                                               const OffboardParams& params) {
  mv::SetPositionTargetLocalNed m;
  m.time_boot_ms = uint32_t((utime / 1000) & 0xFFFFFFFF);
  const Eigen::Vector3d p = mv::ned_from_world(sp.position), v = mv::ned_from_world(sp.velocity),
                        a = mv::ned_from_world(sp.acceleration);
  m.x = float(p.x()), m.y = float(p.y()), m.z = float(p.z());
  m.vx = float(v.x()), m.vy = float(v.y()), m.vz = float(v.z());
  m.afx = float(a.x()), m.afy = float(a.y()), m.afz = float(a.z());
  m.yaw = float(mv::ned_yaw_from_world(sp.yaw));
  m.yaw_rate = float(-sp.yaw_rate);  // about z up in W, about z down in NED
  m.type_mask = 0;                   // every field used: position, velocity, acceleration, yaw, yaw rate
  m.target_system = uint8_t(params.target_system);
  m.target_component = uint8_t(params.target_component);
  m.coordinate_frame = mv::mav_frame::kLocalNed;
  return m;
}

OffboardController::OffboardController(OffboardParams params) : params_(params) {}

void OffboardController::go(int64_t now, State next, std::string reason) {
  if (next == state_ && reason == reason_) return;
  // Only these states send commands: leaving them, no stale command is retried.
  if (next != State::kRequestOffboard && next != State::kArming && next != State::kLanding) pending_.reset();
  transitions_.push_back({now, state_, next, reason});
  state_ = next;
  reason_ = std::move(reason);
  state_since_ = now;
}

std::vector<OffboardController::Transition> OffboardController::take_transitions() {
  std::vector<Transition> out;
  out.swap(transitions_);
  return out;
}

bool OffboardController::in_flight() const {
  return state_ == State::kTakeoff || state_ == State::kFly || state_ == State::kHold ||
         state_ == State::kLanding;
}

bool OffboardController::offboard() const {
  return mv::px4_mode::main_of(custom_mode_) == mv::px4_mode::kMainOffboard;
}

void OffboardController::on_heartbeat(int64_t now, const mv::Heartbeat& hb) {
  heartbeat_utime_ = now;
  armed_ = hb.base_mode & mv::mav_mode_flag::kSafetyArmed;
  custom_mode_ = hb.custom_mode;
  if (state_ == State::kLinkLost) {
    // The vehicle flew its own failsafe meanwhile: what it does now is not the plan's.
    if (armed_) {
      land(now, "the link came back after it was lost: landing");
    } else {
      go(now, State::kLanded, "the link came back after it was lost; the vehicle is disarmed");
    }
  }
}

void OffboardController::on_sys_status(int64_t, const mv::SysStatus& status) {
  battery_percent_ = status.battery_remaining;
}

void OffboardController::on_extended_sys_state(int64_t, const mv::ExtendedSysState& s) {
  landed_state_ = s.landed_state;
}

void OffboardController::on_command_ack(int64_t, const mv::CommandAck& ack) {
  if (!pending_ || ack.command != pending_->id || ack.result == mv::mav_result::kInProgress) return;
  pending_->result = ack.result;
  if (ack.result != mv::mav_result::kAccepted) return;
  // The vehicle acknowledges after the change (and one link keeps its order): the next heartbeat
  // confirms it, and one that contradicts it trips the failsafes.
  if (ack.command == mv::mav_cmd::kDoSetMode) {
    custom_mode_ = mv::px4_mode::custom_mode(uint8_t(std::lround(pending_->param2)),
                                             uint8_t(std::lround(pending_->param3)));
  } else if (ack.command == mv::mav_cmd::kComponentArmDisarm) {
    armed_ = pending_->param1 > 0.5f;
  }
}

void OffboardController::on_estimate(int64_t now, const VehicleEstimate& estimate) {
  estimate_ = estimate;
  estimate_utime_ = now;
}

void OffboardController::on_setpoint(int64_t now, const setpoint::Setpoint& sp) {
  planner_ = sp;
  planner_utime_ = now;
}

void OffboardController::on_mission(int64_t, const Eigen::Vector3d& goal, double goal_tolerance_m) {
  goal_ = goal;
  goal_tolerance_m_ = goal_tolerance_m;
}

void OffboardController::request_land(int64_t now, const std::string& why) {
  if (state_ == State::kLanding) return;
  if (in_flight() || (state_ == State::kArming && armed_)) {
    land(now, why);
    return;
  }
  goal_.reset();  // on the ground: the go is withdrawn
  if (state_ == State::kRequestOffboard || state_ == State::kArming)
    go(now, State::kStandby, why + ": no takeoff");
}

void OffboardController::land(int64_t now, const std::string& why) {
  if (estimate_) hold_ = hold_at(*estimate_);
  descending_ = false;
  go(now, State::kLanding, why);
  command(now, mv::mav_cmd::kNavLand, 0);
}

void OffboardController::command(int64_t now, uint16_t id, float param1, float param2, float param3) {
  pending_ = Pending{id, param1, param2, param3, 0, -1, std::nullopt};
  send_pending(now);
}

void OffboardController::send_pending(int64_t now) {
  mv::CommandLong c;
  c.command = pending_->id;
  c.param1 = pending_->param1, c.param2 = pending_->param2, c.param3 = pending_->param3;
  c.target_system = uint8_t(params_.target_system);
  c.target_component = uint8_t(params_.target_component);
  c.confirmation = uint8_t(pending_->attempts);  // 0 the first time, then each retry's number
  outbox_.push_back(c);
  ++pending_->attempts;
  pending_->sent_utime = now;
  pending_->result.reset();
}

bool OffboardController::link_up(int64_t now) const {
  return heartbeat_utime_ >= 0 && now - heartbeat_utime_ <= us(params_.link_timeout_s);
}

bool OffboardController::estimate_fresh(int64_t now) const {
  return estimate_utime_ >= 0 && now - estimate_utime_ <= us(params_.estimate_timeout_s);
}

setpoint::Setpoint OffboardController::hold_at(const VehicleEstimate& e) const {
  setpoint::Setpoint sp;
  sp.position = e.position;
  const Eigen::Vector3d forward = e.attitude * Eigen::Vector3d::UnitX();
  sp.yaw = std::atan2(forward.y(), forward.x());
  sp.mode = setpoint::Mode::kHover;
  return sp;
}

void OffboardController::check_failsafes(int64_t now) {
  if (heartbeat_utime_ >= 0 && !link_up(now) && state_ != State::kLinkLost && state_ != State::kWaitVehicle) {
    const std::string why = "no heartbeat for " + seconds_text(now - heartbeat_utime_) + ": link lost";
    if (in_flight() || state_ == State::kArming) {
      go(now, State::kLinkLost, why);
    } else if (state_ == State::kPilotControl) {
      reason_ = "the pilot flies; " + why;  // still the pilot's when it comes back
    } else if (state_ != State::kLanded && state_ != State::kRefused) {
      go(now, State::kWaitVehicle, why);
    }
    return;
  }
  if (estimate_utime_ >= 0 && !estimate_fresh(now)) {
    const std::string why = "no estimate for " + seconds_text(now - estimate_utime_) + ": estimate lost";
    if (state_ == State::kTakeoff || state_ == State::kFly || state_ == State::kHold) {
      land(now, why);
      return;
    }
    if (state_ == State::kStandby || state_ == State::kRequestOffboard) {
      go(now, State::kWaitVehicle, why);
      return;
    }
  }
  if (state_ == State::kTakeoff || state_ == State::kFly || state_ == State::kHold) {
    if (!armed_) {
      go(now, landed_state_ == mv::mav_landed_state::kOnGround ? State::kLanded : State::kPilotControl,
         "disarmed by the vehicle");
      return;
    }
    if (!offboard()) {
      go(now, State::kPilotControl,
         "offboard dropped by the vehicle (now main mode " +
             std::to_string(mv::px4_mode::main_of(custom_mode_)) + "): the bridge stands by");
      return;
    }
    if (battery_percent_ >= 0 && battery_percent_ < params_.battery_low_percent) {
      land(now, "battery low: " + std::to_string(battery_percent_) + " %");
      return;
    }
  }
  if (state_ == State::kLanding && !armed_) {
    go(now, State::kLanded, reason_);
  }
}

void OffboardController::advance(int64_t now) {
  // A command's final refusal, or "" while it may still be accepted.
  auto refusal = [&]() -> std::string {
    if (!pending_ || !pending_->result) return "";
    const uint8_t r = *pending_->result;
    if (r == mv::mav_result::kAccepted ||
        (r == mv::mav_result::kTemporarilyRejected && pending_->attempts < params_.command_attempts)) {
      return "";
    }
    return result_name(r);
  };
  auto unanswered = [&] {
    return pending_ && !pending_->result && pending_->attempts >= params_.command_attempts &&
           now - pending_->sent_utime >= us(params_.command_retry_s);
  };
  // A change acknowledged that the vehicle's heartbeats never show, within every try's time.
  const bool overdue = now - state_since_ > us(params_.command_retry_s * (params_.command_attempts + 1));
  switch (state_) {
    case State::kWaitVehicle:
      if (link_up(now) && estimate_fresh(now)) {
        if (armed_) {
          go(now, State::kPilotControl, "the vehicle is armed already: the bridge stands by");
        } else {
          hold_ = hold_at(*estimate_);
          stream_since_ = now;
          go(now, State::kStandby);
        }
      }
      break;
    case State::kStandby:
      hold_ = hold_at(*estimate_);
      if (goal_ && now - stream_since_ >= us(params_.prestream_s)) {
        if (battery_percent_ >= 0 && battery_percent_ < params_.battery_low_percent) {
          go(now, State::kRefused, "battery low: " + std::to_string(battery_percent_) + " %: no takeoff");
          break;
        }
        go(now, State::kRequestOffboard);
        command(now, mv::mav_cmd::kDoSetMode, mv::mav_mode_flag::kCustomModeEnabled,
                mv::px4_mode::kMainOffboard);
      }
      break;
    case State::kRequestOffboard:
      if (!goal_) {
        go(now, State::kStandby, "the mission was withdrawn");
      } else if (const std::string r = refusal(); !r.empty()) {
        go(now, State::kRefused, std::string("offboard refused: ") + r);
      } else if (unanswered()) {
        go(now, State::kRefused, "offboard: no answer to the mode change");
      } else if (overdue) {
        go(now, State::kRefused, "offboard: the vehicle's heartbeat does not show it");
      } else if (pending_ && pending_->result == mv::mav_result::kAccepted && offboard()) {
        go(now, State::kArming);
        command(now, mv::mav_cmd::kComponentArmDisarm, 1);
      }
      break;
    case State::kArming:
      if (const std::string r = refusal(); !r.empty()) {
        go(now, State::kRefused, std::string("arming refused: ") + r);
      } else if (unanswered()) {
        go(now, State::kRefused, "arming: no answer");
      } else if (overdue) {
        go(now, State::kRefused, "arming: the vehicle's heartbeat does not show it armed");
      } else if (!goal_) {
        go(now, State::kStandby, "the mission was withdrawn");
      } else if (pending_ && pending_->result == mv::mav_result::kAccepted && armed_) {
        pending_.reset();
        takeoff_ = hold_;
        takeoff_height_ = std::max(goal_->z(), estimate_->position.z() + params_.takeoff_min_height_m);
        go(now, State::kTakeoff);
      }
      break;
    case State::kTakeoff: {
      const double start_z = hold_.position.z();
      const double climbed = params_.takeoff_speed_mps * double(now - state_since_) / 1e6;
      takeoff_.position.z() = std::min(takeoff_height_, start_z + climbed);
      takeoff_.velocity.z() = takeoff_.position.z() < takeoff_height_ ? params_.takeoff_speed_mps : 0.0;
      if (estimate_->position.z() >= takeoff_height_ - params_.takeoff_reached_m) {
        hold_ = hold_at(*estimate_);  // flown until the planner's first setpoint
        go(now, State::kFly);
      }
      break;
    }
    case State::kFly:
    case State::kHold: {
      const bool fresh = planner_utime_ >= 0 && now - planner_utime_ <= us(params_.setpoint_timeout_s);
      if (fresh && planner_->mode == setpoint::Mode::kLand) {
        land(now, "the flight bridge lands (its failsafe)");
      } else if (goal_ && (estimate_->position - *goal_).norm() <= goal_tolerance_m_ &&
                 estimate_->velocity.norm() <= params_.goal_stop_speed_mps) {
        land(now, "at the goal");
      } else if (state_ == State::kFly && !fresh) {
        hold_ = hold_at(*estimate_);
        go(now, State::kHold,
           "the planner's setpoints are stale (none for " +
               seconds_text(planner_utime_ < 0 ? now - state_since_ : now - planner_utime_) + "): holding");
      } else if (state_ == State::kHold && fresh) {
        go(now, State::kFly, "the planner's setpoints are back");
      } else if (state_ == State::kHold && now - state_since_ >= us(params_.stale_land_after_s)) {
        land(now, "the planner's setpoints stale for " + seconds_text(now - state_since_) + ": landing");
      }
      break;
    }
    case State::kLanding:
      if (pending_ && pending_->id == mv::mav_cmd::kNavLand) {
        std::string r = refusal();
        if (r.empty() && unanswered()) r = "no answer";
        if (!r.empty()) {
          // Down on the bridge's own setpoints in offboard, then disarmed once on the ground.
          reason_ += "; land refused (" + r + "): descending on offboard setpoints";
          pending_.reset();
          descending_ = true;
        }
      }
      if (descending_) {
        hold_.position.z() -= params_.land_speed_mps * double(now - last_tick_utime_) / 1e6;
        hold_.velocity = Eigen::Vector3d(0, 0, -params_.land_speed_mps);
        if (landed_state_ == mv::mav_landed_state::kOnGround && !pending_) {
          command(now, mv::mav_cmd::kComponentArmDisarm, 0);
        }
      }
      break;
    case State::kLanded:
    case State::kRefused:
    case State::kPilotControl:
    case State::kLinkLost: break;
  }
}

std::vector<mv::Message> OffboardController::tick(int64_t now) {
  if (last_tick_utime_ < 0) last_tick_utime_ = now;
  check_failsafes(now);
  advance(now);
  last_tick_utime_ = std::max(last_tick_utime_, now);
  // Retry an unanswered (or temporarily rejected) command.
  if (pending_ && (!pending_->result || *pending_->result == mv::mav_result::kTemporarilyRejected) &&
      pending_->attempts < params_.command_attempts &&
      now - pending_->sent_utime >= us(params_.command_retry_s)) {
    send_pending(now);
  }
  if (now >= next_heartbeat_utime_) {
    mv::Heartbeat hb;
    hb.type = mv::mav_type::kOnboardController;
    hb.autopilot = mv::mav_autopilot::kInvalid;
    hb.system_status = mv::mav_state::kActive;
    outbox_.push_back(hb);
    next_heartbeat_utime_ = now + us(1.0 / params_.heartbeat_rate_hz);
  }
  const setpoint::Setpoint* stream = nullptr;
  switch (state_) {
    case State::kStandby:
    case State::kRequestOffboard:
    case State::kArming:
    case State::kHold:
    case State::kLanding:  // ignored once PX4 lands; keeps it in place if it refused
      stream = &hold_;
      break;
    case State::kTakeoff: stream = &takeoff_; break;
    case State::kFly: stream = planner_ ? &*planner_ : &hold_; break;
    default: break;
  }
  if (stream && now >= next_setpoint_utime_) {
    outbox_.push_back(setpoint_message(*stream, now, params_));
    next_setpoint_utime_ =
        now + us(1.0 / params_.setpoint_rate_hz) - 500;  // half a millisecond early: no beat
  }
  std::vector<mv::Message> out;
  out.swap(outbox_);
  return out;
}

}  // namespace mpcde::px4_bridge
