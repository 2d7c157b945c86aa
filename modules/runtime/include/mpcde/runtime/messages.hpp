// Helpers for lcm-gen message structs: variable arrays and poses.
#pragma once

#include "mpcde/pose_t.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace mpcde {

// lcm-gen's encode() trusts the length field of a variable array; set both together through
// this helper and never by hand.
template <class T, class Count>
void set_array(std::vector<T>& field, Count& count, std::vector<T> values) {
  if (values.size() > std::size_t(std::numeric_limits<Count>::max())) {
    throw std::length_error("set_array: too many elements for the length field");
  }
  field = std::move(values);
  count = Count(field.size());
}

// True when the encoder may be called: every variable array has the length its field claims.
template <class T, class Count>
bool array_consistent(const std::vector<T>& field, Count count) {
  return count >= 0 && field.size() == std::size_t(count);
}

Eigen::Isometry3d to_isometry(const pose_t& pose);
pose_t to_pose(const Eigen::Isometry3d& transform);
pose_t make_pose(const Eigen::Vector3d& position, const Eigen::Quaterniond& orientation);
bool is_finite(const pose_t& pose);
// Heading of the body (or camera) x axis in W about z, rad in (-pi, pi].
double yaw_of(const pose_t& pose);
// |q| - 1, the amount by which the quaternion is not a unit one.
double quaternion_norm_error(const pose_t& pose);
// Finite, its quaternion within 1e-2 of unit norm: a pose a module may take as it is.
bool is_usable_pose(const pose_t& pose);

constexpr int64_t seconds_to_utime(double s) { return int64_t(s * 1e6 + (s >= 0 ? 0.5 : -0.5)); }
constexpr double utime_to_seconds(int64_t utime) { return double(utime) * 1e-6; }

}  // namespace mpcde
