// What a module's consumers rely on in each message it publishes, whatever it was fed: the
// numbers are finite and the shapes consistent. A harness aborts on a broken contract.
#pragma once

#include "mpcde/detection_list_t.hpp"
#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/local_map_t.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/yaw_plan_t.hpp"

#include <cmath>
#include <cstdint>
#include <string>

namespace mpcde::fuzz {

template <class... T>
bool all_finite(const T&... arrays) {
  bool ok = true;
  auto scan = [&ok](const auto& a) {
    for (const auto& v : a) ok = ok && std::isfinite(double(v));
  };
  (scan(arrays), ...);
  return ok;
}

inline std::string broken(const flight_setpoint_t& m) {
  if (!all_finite(m.position, m.velocity, m.acceleration, m.jerk) || !std::isfinite(m.yaw) ||
      !std::isfinite(m.yaw_rate)) {
    return "a setpoint with a non-finite value";
  }
  return "";
}

inline std::string broken(const polynomial_trajectory_t& m) {
  if (m.num_pieces < 1) return "a trajectory without pieces";
  for (const trajectory_piece_t& p : m.pieces) {
    if (!(std::isfinite(p.duration_s) && p.duration_s > 0)) {
      return "a piece of duration " + std::to_string(p.duration_s) + " s (of " +
             std::to_string(m.num_pieces) + " pieces)";
    }
    for (const auto& axis : p.coefficients) {
      if (!all_finite(axis)) return "a trajectory with a non-finite coefficient";
    }
  }
  return "";
}

inline std::string broken(const yaw_plan_t& m) {
  if (!all_finite(m.yaw, m.yaw_rate) || !std::isfinite(m.safety_margin_s) ||
      !(std::isfinite(m.step_s) && m.step_s > 0)) {
    return "a yaw plan with a non-finite value";
  }
  return "";
}

inline std::string broken(const track_list_t& m) {
  for (const track_t& t : m.tracks) {
    if (!all_finite(t.position, t.velocity, t.covariance)) return "a track with a non-finite value";
  }
  return "";
}

inline std::string broken(const detection_list_t& m) {
  for (const detection_t& d : m.detections) {
    if (!all_finite(d.position, d.position_covariance)) return "a detection with a non-finite value";
  }
  return "";
}

inline std::string broken(const local_map_t& m) {
  if (!all_finite(m.origin) || !(std::isfinite(m.resolution_m) && m.resolution_m > 0)) {
    return "a map with a non-finite origin or resolution";
  }
  int64_t cells = 1, runs = 0;
  for (int32_t n : m.size) {
    if (n < 0 || __builtin_mul_overflow(cells, int64_t(n), &cells)) return "a map of impossible size";
  }
  for (int32_t n : m.run_length) {
    if (n < 0) return "a map run of negative length";
    runs += n;
  }
  return runs == cells ? "" : "a map whose runs do not cover its cells";
}

// The contract of the message on a channel of type TYPE_NAME ("" for a type without one here).
inline std::string broken_output(const std::string& type_name, const void* data, int size) {
  auto check = [&](auto tag) -> std::string {
    using T = decltype(tag);
    const auto msg = decode_message<T>(data, size);
    return msg ? broken(*msg) : "an output that does not decode as " + type_name;
  };
  if (type_name == "flight_setpoint_t") return check(flight_setpoint_t{});
  if (type_name == "polynomial_trajectory_t") return check(polynomial_trajectory_t{});
  if (type_name == "yaw_plan_t") return check(yaw_plan_t{});
  if (type_name == "track_list_t") return check(track_list_t{});
  if (type_name == "detection_list_t") return check(detection_list_t{});
  if (type_name == "local_map_t") return check(local_map_t{});
  return "";
}

}  // namespace mpcde::fuzz
