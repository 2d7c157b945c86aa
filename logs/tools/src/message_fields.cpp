#include "mpcde/logs/message_fields.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace mpcde::logs {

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
std::optional<nlohmann::ordered_json> to_json(const std::vector<uint8_t>& bytes) {
  Msg msg;
  if (msg.decode(bytes.data(), 0, int(bytes.size())) != int(bytes.size())) return std::nullopt;
  return JsonWriter::json_of(msg);
}

template <class Msg>
nlohmann::ordered_json json_schema() {
  nlohmann::ordered_json schema = JsonWriter::schema_of<Msg>();
  schema["$schema"] = "https://json-schema.org/draft/2020-12/schema";
  schema["title"] = std::string("mpcde.") + Msg::getTypeName();
  return schema;
}

template <class Msg>
MessageType entry() {
  return {Msg::getTypeName(), Msg::getHash(), &flatten<Msg>, &to_json<Msg>, &json_schema<Msg>};
}

}  // namespace

const std::vector<MessageType>& message_types() {
#define MPCDE_TYPE_ENTRY(type) entry<type>(),
  static const std::vector<MessageType> types = {MPCDE_MESSAGE_TYPES(MPCDE_TYPE_ENTRY)};
#undef MPCDE_TYPE_ENTRY
  return types;
}

std::optional<std::vector<FieldPattern::Segment>> FieldPattern::split(const std::string& path) {
  std::vector<Segment> segments;
  std::size_t pos = 0;
  while (true) {
    Segment s;
    while (pos < path.size() && (std::isalnum((unsigned char)path[pos]) || path[pos] == '_')) {
      s.name += path[pos++];
    }
    if (s.name.empty()) return std::nullopt;
    while (pos < path.size() && path[pos] == '[') {
      const auto close = path.find(']', pos);
      if (close == std::string::npos || close == pos + 1) return std::nullopt;
      const std::string index = path.substr(pos + 1, close - pos - 1);
      if (!std::all_of(index.begin(), index.end(), [](unsigned char c) { return std::isdigit(c); })) {
        return std::nullopt;
      }
      s.indices.push_back(index);
      pos = close + 1;
    }
    segments.push_back(std::move(s));
    if (pos == path.size()) return segments;
    if (path[pos] != '.') return std::nullopt;
    ++pos;
  }
}

FieldPattern FieldPattern::parse(const std::string& text, const std::string& source) {
  if (text == "*") return FieldPattern{text, {}};  // no segment to match: every field
  auto segments = split(text);
  if (!segments) {
    throw std::invalid_argument(source + ": '" + text +
                    "' is not a field path (names and [index] joined by '.', e.g. "
                    "tracks.position or tracks[0].position[2])");
  }
  return FieldPattern{text, std::move(*segments)};
}

bool FieldPattern::matches(const std::string& path) const {
  const auto segments = split(path);
  if (!segments || segments->size() < segments_.size()) return false;
  for (std::size_t i = 0; i < segments_.size(); ++i) {
    const Segment& want = segments_[i];
    const Segment& have = (*segments)[i];
    if (want.name != have.name || want.indices.size() > have.indices.size()) return false;
    if (!std::equal(want.indices.begin(), want.indices.end(), have.indices.begin())) return false;
  }
  return true;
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

}  // namespace mpcde::logs
