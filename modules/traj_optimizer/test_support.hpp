// For the tests and the benchmark: an exact distance field of vertical pillars (cylinders from
// floor to ceiling), with optional boxes of unknown space, over a given map window.
#pragma once

#include "environment.hpp"

#include <Eigen/Core>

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

}  // namespace mpcde::traj_optimizer::test_support
