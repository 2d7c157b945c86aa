// For the tests and the benchmark: an exact distance field of vertical pillars (cylinders from
// floor to ceiling), with optional boxes of unknown space, over a given map window; requests to
// plan over it and an independent look at what was planned.
#pragma once

#include "mpcde/traj_optimizer/environment.hpp"
#include "mpcde/traj_optimizer/trajectory_planner.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <limits>
#include <vector>

namespace mpcde::traj_optimizer::test_support {

struct Pillar {
  Eigen::Vector2d center;
  double radius;
};

struct Box {
  Eigen::Vector3d min, max;
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

class PillarField : public DistanceField {
 public:
  PillarField(MapWindow window, std::vector<Pillar> pillars, std::vector<Box> unknown = {})
      : window_(window), pillars_(std::move(pillars)), unknown_(std::move(unknown)) {}

  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const override {
    double best = std::numeric_limits<double>::infinity();
    for (const Pillar& pillar : pillars_) {
      const Eigen::Vector2d offset = p.head<2>() - pillar.center;
      const double d = offset.norm() - pillar.radius;
      if (d >= best) continue;
      best = d;
      if (gradient) *gradient << offset / offset.norm(), 0;
    }
    if (pillars_.empty()) {
      best = 1e3;
      if (gradient) gradient->setZero();
    }
    return best;
  }
  bool is_unknown(const Eigen::Vector3d& p) const override {
    if (!window_.contains(p)) return true;
    for (const Box& box : unknown_) {
      if (box.contains(p)) return true;
    }
    return false;
  }
  MapWindow window() const override { return window_; }
  const std::vector<Pillar>& pillars() const { return pillars_; }

 private:
  MapWindow window_;
  std::vector<Pillar> pillars_;
  std::vector<Box> unknown_;
};

// A window from MIN to MAX (m) at RESOLUTION.
inline MapWindow make_window(const Eigen::Vector3d& min, const Eigen::Vector3d& max, double resolution) {
  MapWindow w;
  w.origin = min;
  w.resolution = resolution;
  w.size = ((max - min) / resolution).array().round().cast<int>();
  return w;
}

// The obstacle clearance of PlannerParams' defaults, as the tests check it.
constexpr double kClearance = 0.4;

// A request from (0, 0, 1) at rest to GOAL over MAP.
inline PlanRequest request_to(const Eigen::Vector3d& goal, const DistanceField& map, double v_max,
                       double a_max) {
  PlanRequest request;
  request.start.position = Eigen::Vector3d(0, 0, 1);
  request.goal = goal;
  request.max_velocity = v_max;
  request.max_acceleration = a_max;
  request.map = &map;
  return request;
}

struct Measured {
  double max_speed = 0, max_accel = 0, min_obstacle = 1e9, min_neighbour = 1e9;
};

// An independent look at the output, every millisecond.
inline Measured measure(const mpcde::trajectory::PolynomialTrajectory& t, const DistanceField& map,
                 const std::vector<PredictedNeighbour>& neighbours = {}) {
  Measured m;
  for (double s = 0; s <= t.duration(); s += 1e-3) {
    const auto state = t.at(s);
    m.max_speed = std::max(m.max_speed, state.velocity.norm());
    m.max_accel = std::max(m.max_accel, state.acceleration.norm());
    m.min_obstacle = std::min(m.min_obstacle, map.distance(state.position, nullptr));
    for (const auto& n : neighbours) {
      m.min_neighbour = std::min(m.min_neighbour,
                                 ellipsoidal_distance(state.position, n.position_at(s, nullptr), 4.0));
    }
  }
  return m;
}

}  // namespace mpcde::traj_optimizer::test_support
