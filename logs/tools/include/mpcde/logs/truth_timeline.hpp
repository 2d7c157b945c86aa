// The simulator's truth of every drone (WORLD/WORLD_TRUTH in run.lcmlog) as a timeline that the
// log tools query at any time between its samples: what the analysis draws and scores against.
#pragma once

#include "mpcde/world_truth_t.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <vector>

namespace mpcde::logs {

struct DroneTruth {
  int id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();             // m, in W
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // body -> W
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();             // m/s, in W
  Eigen::Isometry3d pose() const;
};

class TruthTimeline {
 public:
  // Keeps MSG as the next sample; false (and not kept) unless it is later than the previous one
  // and every pose and velocity in it is finite.
  bool add(const world_truth_t& msg);

  bool empty() const { return frames_.empty(); }
  int64_t first_utime() const { return frames_.front().utime; }
  int64_t last_utime() const { return frames_.back().utime; }
  double span_s() const;
  // The ids of the drones in any sample, ascending.
  std::vector<int> ids() const;

  // Every drone in both samples around UTIME (at a sample: that sample's): position by cubic
  // Hermite interpolation of the samples' positions and velocities, velocity its derivative,
  // attitude by slerp. nullopt outside [first_utime, last_utime].
  std::optional<std::vector<DroneTruth>> at(int64_t utime) const;
  // Drone ID alone, the same way; nullopt outside the span or where it is missing.
  std::optional<DroneTruth> drone_at(int id, int64_t utime) const;

 private:
  struct Frame {
    int64_t utime;
    std::vector<DroneTruth> drones;
  };
  // The sample at UTIME, or the two around it; false outside the span.
  bool bracket(int64_t utime, const Frame*& before, const Frame*& after) const;
  std::vector<Frame> frames_;
};

}  // namespace mpcde::logs
