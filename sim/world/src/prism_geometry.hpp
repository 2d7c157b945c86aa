// Exact double-precision geometry of one vertical prism, shared by the world queries, the forest
// generator, the drone model of the camera and S_obs. Internal to mpcde_sim_world.
#pragma once

#include "mpcde/sim/world.hpp"

#include <array>

namespace mpcde::sim::detail {

// A prism prepared for fast queries: polygons as half-planes normal . p <= offset.
struct PrismGeom {
  bool cylinder = true;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double radius = 0;
  int edges = 0;
  std::array<Eigen::Vector2d, kMaxPolygonVertices> vertex, normal;  // normal[i]: edge i -> i+1
  std::array<double, kMaxPolygonVertices> offset{};
  double z_min = 0, z_max = 0;
};

// Throws std::invalid_argument on a malformed prism (the rules of make_cylinder/make_polygon).
PrismGeom prepare(const Prism& prism);

// Signed distance from p to the footprint (negative inside).
double footprint_sdf(const PrismGeom& g, const Eigen::Vector2d& p);
// Signed 3-D distance to the prism; convex in p, like any convex body's signed distance.
double prism_sdf(const PrismGeom& g, const Eigen::Vector3d& p);
// Smallest prism_sdf along the segment a-b (a convex function of the segment parameter, so a
// golden-section search finds it to ~1e-12 of the length); stops early once below `stop_below`.
double segment_sdf(const PrismGeom& g, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   double stop_below);

// Where the ray o + t d, t in [0, t_max], enters the prism: t and the outward normal of the face
// it crosses (an origin inside gives t = 0, normal -d). False when it misses within t_max.
bool ray_entry(const PrismGeom& g, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
               double t_max, double& t, Eigen::Vector3d& normal);

}  // namespace mpcde::sim::detail
