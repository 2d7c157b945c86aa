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

namespace {

template <class Msg>
std::optional<Fields> flatten(const std::vector<uint8_t>& bytes) {
  Msg msg;
  if (msg.decode(bytes.data(), 0, int(bytes.size())) != int(bytes.size())) return std::nullopt;
  Fields fields;
  visit_fields(msg, FieldWriter(fields, ""));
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
