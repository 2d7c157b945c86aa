// A hand-placed scene for the tests: one drone 2.6 m ahead of a level camera, a pillar behind it.
#pragma once

#include "mpcde/eval/scene_sampler.hpp"

namespace mpcde::detector::fixtures {

inline Scene one_drone_ahead() {
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.translation() = Eigen::Vector3d(0, 0, 1.5);
  sim::DroneBody drone;
  drone.id = 3;
  drone.pose.translation() = Eigen::Vector3d(2.6, 0.4, 1.7);
  drone.pose.linear() = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()).toRotationMatrix();
  std::vector<sim::Prism> pillars{sim::make_cylinder({6, -1}, 0.3, 0, 4)};
  return Scene{sim::World({{-10, -10, 0}, {10, 10, 4}}, std::move(pillars)), body * sim::body_to_camera_optical(),
               {drone}, sim::Appearance::standard()};
}

}  // namespace mpcde::detector::fixtures
