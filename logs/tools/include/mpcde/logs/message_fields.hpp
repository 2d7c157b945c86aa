// Decoded messages as flat lists of fields, for comparing logs field by field (`mpcde-replay
// diff`) and printing them (`mpcde-log dump`): the fields come from the visitors the build
// generates from lcmtypes/*.lcm (mpcde/fields.hpp), so every field of every type is there; a
// registry keyed by the type's fingerprint (the first 8 bytes of every message) names the type.
#pragma once

#include "mpcde/fields.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace mpcde::logs {

// Integers stay integers (utimes, ids and counts compare exactly), floats widen to double.
using FieldValue = std::variant<int64_t, double, std::string>;

struct Field {
  std::string path;  // e.g. "tracks[2].position[0]"
  FieldValue value;
};
using Fields = std::vector<Field>;

// Appends the fields of one message (or of a nested struct) under a path prefix.
class FieldWriter {
 public:
  FieldWriter(Fields& out, std::string prefix) : out_(out), prefix_(std::move(prefix)) {}

  template <class T>
  void operator()(const std::string& name, const T& value) const {
    put(prefix_ + name, value);
  }

 private:
  template <class T> struct is_vector : std::false_type {};
  template <class T, class A> struct is_vector<std::vector<T, A>> : std::true_type {};

  template <class T>
  void put(const std::string& path, const T& value) const {
    if constexpr (std::is_same_v<T, std::string>) {
      out_.push_back({path, value});
    } else if constexpr (std::is_floating_point_v<T>) {
      out_.push_back({path, double(value)});
    } else if constexpr (std::is_integral_v<T>) {
      out_.push_back({path, int64_t(value)});
    } else if constexpr (std::is_array_v<T> || is_vector<T>::value) {
      for (std::size_t i = 0; i < std::size(value); ++i) {
        put(path + "[" + std::to_string(i) + "]", value[i]);
      }
    } else {
      visit_fields(value, FieldWriter(out_, path + "."));  // a nested lcm struct
    }
  }

  Fields& out_;
  std::string prefix_;
};

// A field path pattern: "tracks.position" matches tracks[i].position[j] for every i and j (and
// everything below it); an index in the pattern pins it: "tracks[0].position[2]"; "*" matches
// every field.
class FieldPattern {
 public:
  // Throws std::invalid_argument naming SOURCE (the option as given) when TEXT is not a field
  // path.
  static FieldPattern parse(const std::string& text, const std::string& source);
  bool matches(const std::string& path) const;
  const std::string& text() const { return text_; }

 private:
  struct Segment {
    std::string name;
    std::vector<std::string> indices;
  };
  FieldPattern(std::string text, std::vector<Segment> segments)
      : text_(std::move(text)), segments_(std::move(segments)) {}
  static std::optional<std::vector<Segment>> split(const std::string& path);
  std::string text_;
  std::vector<Segment> segments_;
};

// A message as a JSON object (fields in declaration order, nested structs as objects, arrays as
// arrays; a NaN or infinity, which JSON cannot hold, as null), and the JSON Schema (draft
// 2020-12) of its type.
class JsonWriter {
 public:
  explicit JsonWriter(nlohmann::ordered_json& out) : out_(out) {}

  template <class T>
  void operator()(const std::string& name, const T& value) const {
    out_[name] = json_of(value);
  }

  template <class T>
  static nlohmann::ordered_json json_of(const T& value) {
    if constexpr (std::is_same_v<T, std::string>) {
      return value;
    } else if constexpr (std::is_floating_point_v<T>) {
      return std::isfinite(value) ? nlohmann::ordered_json(double(value)) : nlohmann::ordered_json(nullptr);
    } else if constexpr (std::is_same_v<T, bool>) {
      return value;
    } else if constexpr (std::is_integral_v<T>) {
      return int64_t(value);
    } else if constexpr (std::is_array_v<T> || is_vector<T>::value) {
      nlohmann::ordered_json array = nlohmann::ordered_json::array();
      for (const auto& element : value) array.push_back(json_of(element));
      return array;
    } else {
      nlohmann::ordered_json object = nlohmann::ordered_json::object();
      visit_fields(value, JsonWriter(object));
      return object;
    }
  }

  template <class T>
  static nlohmann::ordered_json schema_of() {
    if constexpr (std::is_same_v<T, std::string>) {
      return {{"type", "string"}};
    } else if constexpr (std::is_floating_point_v<T>) {
      return {{"type", {"number", "null"}}};
    } else if constexpr (std::is_same_v<T, bool>) {
      return {{"type", "boolean"}};
    } else if constexpr (std::is_integral_v<T>) {
      return {{"type", "integer"}};
    } else if constexpr (std::is_array_v<T>) {
      return {{"type", "array"}, {"items", schema_of<std::remove_extent_t<T>>()},
              {"minItems", std::extent_v<T>}, {"maxItems", std::extent_v<T>}};
    } else if constexpr (is_vector<T>::value) {
      return {{"type", "array"}, {"items", schema_of<typename T::value_type>()}};
    } else {
      nlohmann::ordered_json properties = nlohmann::ordered_json::object();
      visit_fields(T{}, [&](const std::string& name, const auto& field) {
        properties[name] = schema_of<std::remove_cv_t<std::remove_reference_t<decltype(field)>>>();
      });
      return {{"type", "object"}, {"properties", properties}};
    }
  }

 private:
  template <class T> struct is_vector : std::false_type {};
  template <class T, class A> struct is_vector<std::vector<T, A>> : std::true_type {};
  nlohmann::ordered_json& out_;
};

struct MessageType {
  std::string name;  // lcm type name without the package, e.g. "track_list_t"
  int64_t fingerprint;
  // The message's fields, or nullopt if BYTES do not decode as this type.
  std::optional<Fields> (*flatten)(const std::vector<uint8_t>& bytes);
  // The message as JSON, or nullopt if BYTES do not decode as this type.
  std::optional<nlohmann::ordered_json> (*to_json)(const std::vector<uint8_t>& bytes);
  // The JSON Schema of the type's JSON.
  nlohmann::ordered_json (*json_schema)();
};

// Every type of lcmtypes/.
const std::vector<MessageType>& message_types();
// The registered type whose fingerprint BYTES start with, or nullptr (unknown type, or too short).
const MessageType* find_type(const std::vector<uint8_t>& bytes);
// The fingerprint BYTES start with, as lcm encodes it (nullopt if shorter than 8 bytes).
std::optional<int64_t> fingerprint_of(const std::vector<uint8_t>& bytes);

// A value as text: integers as they are, doubles in the shortest form that reads back exactly,
// strings quoted.
std::string to_text(const FieldValue& value);

}  // namespace mpcde::logs
