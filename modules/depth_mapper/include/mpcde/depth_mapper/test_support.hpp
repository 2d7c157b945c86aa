// For the shell's tests: what the depth mapper publishes, collected, and odometry to feed it.
#pragma once

#include "mpcde/local_map_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/runtime/messages.hpp"

#include <lcm/lcm-cpp.hpp>

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace mpcde::depth_mapper::test_support {

struct MapCollector {
  std::vector<local_map_t> maps;
  void on_map(const lcm::ReceiveBuffer*, const std::string&, const local_map_t* msg) {
    maps.push_back(*msg);
  }
};

inline odometry_t odometry_at(int64_t utime, const Eigen::Vector3d& position) {
  odometry_t msg{};
  msg.utime = utime;
  msg.pose = make_pose(position, Eigen::Quaterniond::Identity());
  return msg;
}

}  // namespace mpcde::depth_mapper::test_support
