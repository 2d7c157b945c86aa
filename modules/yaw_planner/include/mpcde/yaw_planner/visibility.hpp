// Seeing neighbours: the camera's field of view, the visibility reward of the exploring mode
// (paper Eq. 4) and the observing yaw (Eq. 6 as a circular mean, paper reading R4).
#pragma once

#include "mpcde/geometry/camera_model.hpp"

#include <Eigen/Core>

#include <cmath>
#include <optional>
#include <vector>

namespace mpcde::yaw_planner {

// The camera looks along body x: a yaw is where it looks.
using geometry::CameraModel;

// A target as seen from an observer, before any yaw is chosen.
struct Sighting {
  double bearing = 0;     // rad, direction in the horizontal plane
  double distance = 0;    // m
  bool in_range = false;  // within range and the vertical field of view
};

Sighting sight(const CameraModel& camera, const Eigen::Vector3d& observer,
               const Eigen::Vector3d& target);

// Whether the camera looking along YAW sees the target of SIGHTING (occlusion aside).
bool in_view(const CameraModel& camera, const Sighting& sighting, double yaw);

// Eq. 4 at one sample, normalised to [0, 1]: the share of the targets' weights 1 / (d + epsilon)
// that lies in view along YAW (1: every target in view). 0 without targets.
double visibility_share(const CameraModel& camera, const std::vector<Sighting>& targets, double yaw,
                        double epsilon_m);

// Eq. 6 corrected: the circular mean of the targets' bearings weighted by 1 / (d + epsilon);
// nullopt without targets or when the weighted bearings cancel out.
std::optional<double> observing_yaw(const std::vector<Sighting>& targets, double epsilon_m);

}  // namespace mpcde::yaw_planner
