// mavlink-codec-check: this codec on the command line, for the cross-check against node-mavlink
// (tests/mavlink/cross_check.mjs), which drives it.
//   encode            JSON lines: every message here, with random fields, with its trailing
//                     fields zero (a truncated payload) and all zero; each {name, fields, hex}
//   decode            reads JSON lines {hex}, writes for each {messages: [{name, system_id,
//                     component_id, fields}], counts: {...}} (a fresh parser per line)
#include "mpcde/mavlink/messages.hpp"

#include <nlohmann/json.hpp>

#include <iostream>
#include <random>
#include <string>

namespace {

using namespace mpcde::mavlink;
using nlohmann::json;

std::string to_hex(const std::vector<uint8_t>& bytes) {
  static const char* digits = "0123456789abcdef";
  std::string s;
  for (uint8_t b : bytes) s += {digits[b >> 4], digits[b & 15]};
  return s;
}

std::vector<uint8_t> from_hex(const std::string& s) {
  std::vector<uint8_t> out;
  for (std::size_t i = 0; i + 1 < s.size(); i += 2) out.push_back(uint8_t(std::stoi(s.substr(i, 2), nullptr, 16)));
  return out;
}

// Sets every field at or after field FROM (in wire order; an array is one field) to a random
// value, or to zero.
struct Filler {
  std::mt19937_64& rng;
  int from;
  bool zero;
  int index = 0;
  template <class T> T value() {
    if (zero) return T(0);
    if constexpr (std::is_floating_point_v<T>) return T(std::uniform_real_distribution<double>(-1000, 1000)(rng));
    if constexpr (sizeof(T) == 8) return T(rng() >> 12);  // within 2^52: exact as a JSON number
    return T(rng());
  }
  template <class T, std::size_t N> void operator()(const char*, std::array<T, N>& values) {
    if (index++ < from) return;
    if constexpr (std::is_same_v<T, char>) {
      values.fill(0);
      const std::size_t length = zero ? 0 : 1 + rng() % N;
      for (std::size_t i = 0; i < length; ++i) values[i] = char('a' + rng() % 26);
    } else {
      for (T& v : values) v = value<T>();
    }
  }
  template <class T> void operator()(const char*, T& field) {
    if (index++ < from) return;
    field = value<T>();
  }
};

struct FieldCounter {
  int count = 0;
  template <class T> void operator()(const char*, const T&) { ++count; }
};

struct JsonOut {
  json& out;
  template <class T, std::size_t N> void operator()(const char* name, const std::array<T, N>& values) {
    if constexpr (std::is_same_v<T, char>) {
      out[name] = std::string(values.data(), strnlen(values.data(), N));
    } else {
      json a = json::array();
      for (const T& v : values) a.push_back(double(v));
      out[name] = a;
    }
  }
  template <class T> void operator()(const char* name, const T& value) {
    if constexpr (std::is_floating_point_v<T>) {
      out[name] = double(value);
    } else {
      out[name] = int64_t(value);
    }
  }
};

json fields_of(const Message& msg) {
  json out = json::object();
  std::visit([&](auto m) {
    JsonOut j{out};
    m.fields(j);
  }, msg);
  return out;
}

template <std::size_t I = 0> void encode_all(std::mt19937_64& rng, Encoder& encoder) {
  if constexpr (I < std::variant_size_v<Message>) {
    using M = std::variant_alternative_t<I, Message>;
    M probe;
    FieldCounter counter;
    probe.fields(counter);
    // Random in full, random with the last third zero (a truncated payload), all zero.
    for (int variant = 0; variant < 3; ++variant) {
      M m;
      Filler fill{rng, 0, variant == 2};
      m.fields(fill);
      if (variant == 1) {
        Filler zero_tail{rng, counter.count - std::max(1, counter.count / 3), true};
        m.fields(zero_tail);
      }
      const Message msg(m);
      std::cout << json{{"name", M::kName}, {"fields", fields_of(msg)}, {"hex", to_hex(encoder.encode(msg))}}.dump()
                << "\n";
    }
    encode_all<I + 1>(rng, encoder);
  }
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc > 1 ? argv[1] : "";
  if (mode == "encode") {
    std::mt19937_64 rng(20261224);
    Encoder encoder(42, 191);
    encode_all(rng, encoder);
    return 0;
  }
  if (mode == "decode") {
    std::string line;
    while (std::getline(std::cin, line)) {
      MessageParser parser;
      const json in = json::parse(line, nullptr, false);
      if (in.is_discarded() || !in.contains("hex")) {
        std::cerr << "mavlink-codec-check: not a JSON line with a hex field: " << line << "\n";
        return 2;
      }
      const std::vector<uint8_t> bytes = from_hex(in["hex"].get<std::string>());
      json messages = json::array();
      for (const auto& r : parser.feed(bytes.data(), bytes.size())) {
        messages.push_back({{"name", name_of(r.message)},
                            {"system_id", r.system_id},
                            {"component_id", r.component_id},
                            {"fields", fields_of(r.message)}});
      }
      const ParseCounts& c = parser.counts();
      std::cout << json{{"messages", messages},
                        {"counts",
                         {{"frames", c.frames},
                          {"bad_checksum", c.bad_checksum},
                          {"unknown_message", c.unknown_message},
                          {"signed_refused", c.signed_refused},
                          {"mavlink1", c.mavlink1},
                          {"garbage_bytes", c.garbage_bytes}}}}
                       .dump()
                << "\n";
    }
    return 0;
  }
  std::cerr << "usage: mavlink-codec-check encode | decode < lines\n";
  return 2;
}
