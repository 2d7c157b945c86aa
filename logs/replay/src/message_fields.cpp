#include "mpcde/replay/message_fields.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/local_map_t.hpp"
#include "mpcde/module_status_t.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/replan_request_t.hpp"
#include "mpcde/shared_trajectory_t.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/yaw_plan_t.hpp"

#include <cstdio>
#include <cstdlib>

namespace mpcde::replay {

// One per type, every field in declaration order: a field added to a .lcm file and not here is
// not compared, so keep these beside the types' changes.
void describe(const FieldWriter& f, const pose_t& m) {
  f("position", m.position);
  f("orientation", m.orientation);
}

void describe(const FieldWriter& f, const module_status_t& m) {
  f("utime", m.utime);
  f("drone_id", m.drone_id);
  f("module", m.module);
  f("health", m.health);
  f("messages_received", m.messages_received);
  f("messages_rejected", m.messages_rejected);
  f("messages_published", m.messages_published);
  f("warnings", m.warnings);
  f("last_error", m.last_error);
}

void describe(const FieldWriter& f, const local_map_t& m) {
  f("utime", m.utime);
  f("origin", m.origin);
  f("resolution_m", m.resolution_m);
  f("size", m.size);
  f("num_runs", m.num_runs);
  f("run_length", m.run_length);
  f("run_state", m.run_state);
}

void describe(const FieldWriter& f, const detection_t& m) {
  f("box_min", m.box_min);
  f("box_max", m.box_max);
  f("score", m.score);
  f("class_id", m.class_id);
  f("depth_m", m.depth_m);
  f("position", m.position);
  f("position_covariance", m.position_covariance);
}

void describe(const FieldWriter& f, const detection_list_t& m) {
  f("utime", m.utime);
  f("camera_pose", m.camera_pose);
  f("num_detections", m.num_detections);
  f("detections", m.detections);
}

void describe(const FieldWriter& f, const track_t& m) {
  f("id", m.id);
  f("status", m.status);
  f("position", m.position);
  f("velocity", m.velocity);
  f("covariance", m.covariance);
  f("last_seen_utime", m.last_seen_utime);
  f("hits", m.hits);
}

void describe(const FieldWriter& f, const track_list_t& m) {
  f("utime", m.utime);
  f("num_tracks", m.num_tracks);
  f("tracks", m.tracks);
}

void describe(const FieldWriter& f, const yaw_plan_t& m) {
  f("utime", m.utime);
  f("mode", m.mode);
  f("safety_margin_s", m.safety_margin_s);
  f("safe_time_s", m.safe_time_s);
  f("step_s", m.step_s);
  f("num_steps", m.num_steps);
  f("yaw", m.yaw);
  f("yaw_rate", m.yaw_rate);
}

void describe(const FieldWriter& f, const replan_request_t& m) {
  f("utime", m.utime);
  f("reasons", m.reasons);
  f("safety_margin_s", m.safety_margin_s);
  f("nearest_neighbour_m", m.nearest_neighbour_m);
}

void describe(const FieldWriter& f, const trajectory_piece_t& m) {
  f("duration_s", m.duration_s);
  f("coefficients", m.coefficients);
}

void describe(const FieldWriter& f, const polynomial_trajectory_t& m) {
  f("utime", m.utime);
  f("start_utime", m.start_utime);
  f("trajectory_id", m.trajectory_id);
  f("num_pieces", m.num_pieces);
  f("pieces", m.pieces);
}

void describe(const FieldWriter& f, const shared_trajectory_t& m) {
  f("utime", m.utime);
  f("sender_id", m.sender_id);
  f("trajectory", m.trajectory);
}

void describe(const FieldWriter& f, const flight_setpoint_t& m) {
  f("utime", m.utime);
  f("position", m.position);
  f("velocity", m.velocity);
  f("acceleration", m.acceleration);
  f("jerk", m.jerk);
  f("yaw", m.yaw);
  f("yaw_rate", m.yaw_rate);
  f("mode", m.mode);
}

namespace {

template <class Msg>
std::optional<Fields> flatten(const std::vector<uint8_t>& bytes) {
  Msg msg;
  if (msg.decode(bytes.data(), 0, int(bytes.size())) != int(bytes.size())) return std::nullopt;
  Fields fields;
  describe(FieldWriter(fields, ""), msg);
  return fields;
}

template <class Msg>
MessageType entry() {
  return {Msg::getTypeName(), Msg::getHash(), &flatten<Msg>};
}

}  // namespace

const std::vector<MessageType>& message_types() {
  static const std::vector<MessageType> types = {
      entry<module_status_t>(),
      entry<local_map_t>(),
      entry<detection_list_t>(),
      entry<track_list_t>(),
      entry<yaw_plan_t>(),
      entry<replan_request_t>(),
      entry<polynomial_trajectory_t>(),
      entry<shared_trajectory_t>(),
      entry<flight_setpoint_t>(),
  };
  return types;
}

std::optional<int64_t> fingerprint_of(const std::vector<uint8_t>& bytes) {
  if (bytes.size() < 8) return std::nullopt;
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | bytes[std::size_t(i)];
  return int64_t(v);
}

const MessageType* find_type(const std::vector<uint8_t>& bytes) {
  const auto fingerprint = fingerprint_of(bytes);
  if (!fingerprint) return nullptr;
  for (const MessageType& t : message_types()) {
    if (t.fingerprint == *fingerprint) return &t;
  }
  return nullptr;
}

std::string to_text(const FieldValue& value) {
  if (const auto* i = std::get_if<int64_t>(&value)) return std::to_string(*i);
  if (const auto* s = std::get_if<std::string>(&value)) return "\"" + *s + "\"";
  const double d = std::get<double>(value);
  char text[32];
  for (int digits = 1; digits <= 17; ++digits) {
    std::snprintf(text, sizeof text, "%.*g", digits, d);
    if (std::strtod(text, nullptr) == d) break;
  }
  return text;
}

}  // namespace mpcde::replay
