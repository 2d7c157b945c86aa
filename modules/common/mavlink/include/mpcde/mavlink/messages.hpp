// The MAVLink 2 messages the PX4 bridge and the simulator's test vehicle exchange (common.xml),
// each a struct whose fields() lists its wire order once: the fields sorted by type size, the
// extensions after them as declared. That one list encodes and decodes. Enum values used with
// them follow, from common.xml and PX4's px4_custom_mode.h.
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "mpcde/mavlink/protocol.hpp"

namespace mpcde::mavlink {

// ---- enums (values from the specification) ----
namespace mav_type {
constexpr uint8_t kQuadrotor = 2, kGcs = 6, kOnboardController = 18;
}
namespace mav_autopilot {
constexpr uint8_t kInvalid = 8, kPx4 = 12;
}
namespace mav_mode_flag {
constexpr uint8_t kCustomModeEnabled = 1, kSafetyArmed = 128;
}
namespace mav_state {
constexpr uint8_t kStandby = 3, kActive = 4, kCritical = 5, kEmergency = 6;
}
namespace mav_cmd {
constexpr uint16_t kNavLand = 21, kDoSetMode = 176, kComponentArmDisarm = 400;
}
namespace mav_result {
constexpr uint8_t kAccepted = 0, kTemporarilyRejected = 1, kDenied = 2, kUnsupported = 3, kFailed = 4,
                  kInProgress = 5;
}
namespace mav_landed_state {
constexpr uint8_t kUndefined = 0, kOnGround = 1, kInAir = 2, kTakeoff = 3, kLanding = 4;
}
namespace mav_frame {
constexpr uint8_t kLocalNed = 1;
}
namespace mav_severity {
constexpr uint8_t kEmergency = 0, kAlert = 1, kCritical = 2, kError = 3, kWarning = 4, kNotice = 5, kInfo = 6,
                  kDebug = 7;
}
namespace mav_estimator_type {
constexpr uint8_t kVio = 3;
}
// POSITION_TARGET_TYPEMASK: a set bit means "ignore this field".
namespace type_mask {
constexpr uint16_t kIgnorePosition = 0x7, kIgnoreVelocity = 0x38, kIgnoreAcceleration = 0x1C0,
                   kForceSet = 0x200, kIgnoreYaw = 0x400, kIgnoreYawRate = 0x800;
}
// PX4's custom_mode: main mode in bits 16-23, sub mode (AUTO's) in bits 24-31.
namespace px4_mode {
constexpr uint8_t kMainPosctl = 3, kMainAuto = 4, kMainOffboard = 6;
constexpr uint8_t kAutoReady = 1, kAutoTakeoff = 2, kAutoLoiter = 3, kAutoLand = 6;
constexpr uint32_t custom_mode(uint8_t main, uint8_t sub = 0) {
  return (uint32_t(main) << 16) | (uint32_t(sub) << 24);
}
constexpr uint8_t main_of(uint32_t custom_mode) {
  return uint8_t((custom_mode >> 16) & 0xFF);
}
}  // namespace px4_mode

// ---- messages ----
struct Heartbeat {
  static constexpr uint32_t kId = 0;
  static constexpr uint8_t kCrcExtra = 50;
  static constexpr const char* kName = "HEARTBEAT";
  uint32_t custom_mode = 0;
  uint8_t type = 0, autopilot = 0, base_mode = 0, system_status = 0, mavlink_version = 3;
  template <class Io>
  void fields(Io& io) {
    io("custom_mode", custom_mode), io("type", type), io("autopilot", autopilot), io("base_mode", base_mode),
        io("system_status", system_status), io("mavlink_version", mavlink_version);
  }
};

struct SysStatus {
  static constexpr uint32_t kId = 1;
  static constexpr uint8_t kCrcExtra = 124;
  static constexpr const char* kName = "SYS_STATUS";
  uint32_t onboard_control_sensors_present = 0, onboard_control_sensors_enabled = 0,
           onboard_control_sensors_health = 0;
  uint16_t load = 0;             // d%
  uint16_t voltage_battery = 0;  // mV, UINT16_MAX: unknown
  int16_t current_battery = -1;  // cA, -1: unknown
  uint16_t drop_rate_comm = 0, errors_comm = 0, errors_count1 = 0, errors_count2 = 0, errors_count3 = 0,
           errors_count4 = 0;
  int8_t battery_remaining = -1;  // %, -1: unknown
  uint32_t onboard_control_sensors_present_extended = 0, onboard_control_sensors_enabled_extended = 0,
           onboard_control_sensors_health_extended = 0;  // extensions
  template <class Io>
  void fields(Io& io) {
    io("onboard_control_sensors_present", onboard_control_sensors_present),
        io("onboard_control_sensors_enabled", onboard_control_sensors_enabled),
        io("onboard_control_sensors_health", onboard_control_sensors_health), io("load", load),
        io("voltage_battery", voltage_battery), io("current_battery", current_battery),
        io("drop_rate_comm", drop_rate_comm), io("errors_comm", errors_comm),
        io("errors_count1", errors_count1), io("errors_count2", errors_count2),
        io("errors_count3", errors_count3), io("errors_count4", errors_count4),
        io("battery_remaining", battery_remaining),
        io("onboard_control_sensors_present_extended", onboard_control_sensors_present_extended),
        io("onboard_control_sensors_enabled_extended", onboard_control_sensors_enabled_extended),
        io("onboard_control_sensors_health_extended", onboard_control_sensors_health_extended);
  }
};

struct CommandLong {
  static constexpr uint32_t kId = 76;
  static constexpr uint8_t kCrcExtra = 152;
  static constexpr const char* kName = "COMMAND_LONG";
  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  uint16_t command = 0;
  uint8_t target_system = 0, target_component = 0, confirmation = 0;
  template <class Io>
  void fields(Io& io) {
    io("param1", param1), io("param2", param2), io("param3", param3), io("param4", param4),
        io("param5", param5), io("param6", param6), io("param7", param7);
    io("command", command), io("target_system", target_system), io("target_component", target_component),
        io("confirmation", confirmation);
  }
};

struct CommandAck {
  static constexpr uint32_t kId = 77;
  static constexpr uint8_t kCrcExtra = 143;
  static constexpr const char* kName = "COMMAND_ACK";
  uint16_t command = 0;
  uint8_t result = 0;
  uint8_t progress = 0;  // extensions from here
  int32_t result_param2 = 0;
  uint8_t target_system = 0, target_component = 0;
  template <class Io>
  void fields(Io& io) {
    io("command", command), io("result", result), io("progress", progress),
        io("result_param2", result_param2), io("target_system", target_system),
        io("target_component", target_component);
  }
};

// The setpoint fields both position-target messages share, in their wire order after time_boot_ms.
struct PositionTarget {
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;        // m, local NED
  float vx = 0, vy = 0, vz = 0;     // m/s
  float afx = 0, afy = 0, afz = 0;  // m/s^2
  float yaw = 0, yaw_rate = 0;      // rad, rad/s
  uint16_t type_mask = 0;
  template <class Io>
  void target_fields(Io& io) {
    io("time_boot_ms", time_boot_ms), io("x", x), io("y", y), io("z", z), io("vx", vx), io("vy", vy),
        io("vz", vz), io("afx", afx), io("afy", afy), io("afz", afz), io("yaw", yaw),
        io("yaw_rate", yaw_rate), io("type_mask", type_mask);
  }
};

struct SetPositionTargetLocalNed : PositionTarget {
  static constexpr uint32_t kId = 84;
  static constexpr uint8_t kCrcExtra = 143;
  static constexpr const char* kName = "SET_POSITION_TARGET_LOCAL_NED";
  uint8_t target_system = 0, target_component = 0, coordinate_frame = mav_frame::kLocalNed;
  template <class Io>
  void fields(Io& io) {
    target_fields(io);
    io("target_system", target_system), io("target_component", target_component),
        io("coordinate_frame", coordinate_frame);
  }
};

struct PositionTargetLocalNed : PositionTarget {
  static constexpr uint32_t kId = 85;
  static constexpr uint8_t kCrcExtra = 140;
  static constexpr const char* kName = "POSITION_TARGET_LOCAL_NED";
  uint8_t coordinate_frame = mav_frame::kLocalNed;
  template <class Io>
  void fields(Io& io) {
    target_fields(io);
    io("coordinate_frame", coordinate_frame);
  }
};

struct LocalPositionNed {
  static constexpr uint32_t kId = 32;
  static constexpr uint8_t kCrcExtra = 185;
  static constexpr const char* kName = "LOCAL_POSITION_NED";
  uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0, vx = 0, vy = 0, vz = 0;
  template <class Io>
  void fields(Io& io) {
    io("time_boot_ms", time_boot_ms), io("x", x), io("y", y), io("z", z), io("vx", vx), io("vy", vy),
        io("vz", vz);
  }
};

struct AttitudeQuaternion {
  static constexpr uint32_t kId = 31;
  static constexpr uint8_t kCrcExtra = 246;
  static constexpr const char* kName = "ATTITUDE_QUATERNION";
  uint32_t time_boot_ms = 0;
  float q1 = 1, q2 = 0, q3 = 0, q4 = 0;               // w, x, y, z: FRD body to NED
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;  // rad/s, FRD
  std::array<float, 4> repr_offset_q{};               // extension
  template <class Io>
  void fields(Io& io) {
    io("time_boot_ms", time_boot_ms), io("q1", q1), io("q2", q2), io("q3", q3), io("q4", q4),
        io("rollspeed", rollspeed), io("pitchspeed", pitchspeed), io("yawspeed", yawspeed);
    io("repr_offset_q", repr_offset_q);
  }
};

struct Odometry {
  static constexpr uint32_t kId = 331;
  static constexpr uint8_t kCrcExtra = 91;
  static constexpr const char* kName = "ODOMETRY";
  uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;           // m, in frame_id (local NED)
  std::array<float, 4> q{1, 0, 0, 0};  // w, x, y, z: child frame (FRD body) to frame_id
  float vx = 0, vy = 0, vz = 0;        // m/s, in child_frame_id (PX4 sends body FRD)
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 21>
      pose_covariance{};  // upper triangle of 6x6 (x y z roll pitch yaw); NaN first: unknown
  std::array<float, 21> velocity_covariance{};
  uint8_t frame_id = 0, child_frame_id = 0;       // MAV_FRAME
  uint8_t reset_counter = 0, estimator_type = 0;  // extensions from here
  int8_t quality = 0;
  template <class Io>
  void fields(Io& io) {
    io("time_usec", time_usec), io("x", x), io("y", y), io("z", z);
    io("q", q);
    io("vx", vx), io("vy", vy), io("vz", vz), io("rollspeed", rollspeed), io("pitchspeed", pitchspeed),
        io("yawspeed", yawspeed);
    io("pose_covariance", pose_covariance);
    io("velocity_covariance", velocity_covariance);
    io("frame_id", frame_id), io("child_frame_id", child_frame_id), io("reset_counter", reset_counter),
        io("estimator_type", estimator_type), io("quality", quality);
  }
};

struct ExtendedSysState {
  static constexpr uint32_t kId = 245;
  static constexpr uint8_t kCrcExtra = 130;
  static constexpr const char* kName = "EXTENDED_SYS_STATE";
  uint8_t vtol_state = 0, landed_state = 0;
  template <class Io>
  void fields(Io& io) {
    io("vtol_state", vtol_state), io("landed_state", landed_state);
  }
};

struct StatusText {
  static constexpr uint32_t kId = 253;
  static constexpr uint8_t kCrcExtra = 83;
  static constexpr const char* kName = "STATUSTEXT";
  uint8_t severity = 0;
  std::array<char, 50> text{};  // not terminated when all 50 are used
  uint16_t id = 0;              // extensions
  uint8_t chunk_seq = 0;
  template <class Io>
  void fields(Io& io) {
    io("severity", severity);
    io("text", text);
    io("id", id), io("chunk_seq", chunk_seq);
  }
  std::string text_string() const { return std::string(text.data(), strnlen(text.data(), text.size())); }
  void set_text(const std::string& s) {
    text.fill(0);
    std::memcpy(text.data(), s.data(), std::min(s.size(), text.size()));
  }
};

using Message = std::variant<Heartbeat, SysStatus, CommandLong, CommandAck, SetPositionTargetLocalNed,
                             PositionTargetLocalNed, LocalPositionNed, AttitudeQuaternion, Odometry,
                             ExtendedSysState, StatusText>;

// CRC_EXTRA of the messages above (what a FrameParser needs), nullopt for any other id.
std::optional<uint8_t> crc_extra_of(uint32_t message_id);
// The message FRAME carries (its payload zero-padded to full length; bytes beyond it, from a
// newer definition, ignored); nullopt for an id not above.
std::optional<Message> decode(const Frame& frame);
// The full-length payload of MSG, and its id and CRC_EXTRA.
std::vector<uint8_t> payload_of(const Message& msg);
uint32_t id_of(const Message& msg);
uint8_t crc_extra_of(const Message& msg);
const char* name_of(const Message& msg);

// Numbers the frames one side sends (seq wraps at 256) and names it (system and component id).
class Encoder {
 public:
  Encoder(uint8_t system_id, uint8_t component_id) : system_id_(system_id), component_id_(component_id) {}
  std::vector<uint8_t> encode(const Message& msg);
  uint8_t system_id() const { return system_id_; }
  uint8_t component_id() const { return component_id_; }

 private:
  uint8_t system_id_, component_id_;
  uint8_t seq_ = 0;
};

// A parser of the messages above: frames in, messages out, every refusal counted.
class MessageParser {
 public:
  struct Received {
    uint8_t system_id, component_id;
    Message message;
  };
  MessageParser() : frames_(static_cast<std::optional<uint8_t> (*)(uint32_t)>(&crc_extra_of)) {}
  std::vector<Received> feed(const uint8_t* bytes, std::size_t size);
  const ParseCounts& counts() const { return frames_.counts(); }
  const std::string& last_problem() const { return frames_.last_problem(); }

 private:
  FrameParser frames_;
};

}  // namespace mpcde::mavlink
