// The static world: a bounded box (floor at bounds.min.z, ceiling at bounds.max.z) holding
// obstacles that are vertical prisms (cylinders, or convex polygons for walls and boxes).
// Footprints live in a Box2D world, whose broad phase finds the candidates of every query; the
// answers themselves are computed exactly, in double precision, from the prism data.
#pragma once

#include <Eigen/Core>

#include <limits>
#include <memory>
#include <vector>

namespace mpcde::sim {

// Most vertices a polygon footprint may have (Box2D's b2_maxPolygonVertices).
inline constexpr int kMaxPolygonVertices = 8;

struct Prism {
  enum class Shape { kCylinder, kPolygon };
  Shape shape = Shape::kCylinder;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // polygons: the vertex centroid
  double radius = 0;                                 // polygons: bounding radius about center
  std::vector<Eigen::Vector2d> vertices;             // polygons: counter-clockwise, convex
  double z_min = 0, z_max = 3;
};

// All throw std::invalid_argument on a degenerate prism: radius or sides not positive,
// z_max <= z_min, non-finite numbers.
Prism make_cylinder(Eigen::Vector2d center, double radius, double z_min, double z_max);
// size = (length along the yawed x axis, width); yaw in rad, counter-clockwise.
Prism make_box(Eigen::Vector2d center, Eigen::Vector2d size, double yaw, double z_min, double z_max);
// 3 to kMaxPolygonVertices vertices forming a strictly convex polygon (no three collinear, every
// edge at least 1 cm so Box2D keeps it intact), in either winding: clockwise input is reversed.
Prism make_polygon(std::vector<Eigen::Vector2d> vertices, double z_min, double z_max);

struct Bounds {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
};

struct RayHit {
  enum class Surface { kNone, kObstacle, kFloor, kCeiling };
  Surface surface = Surface::kNone;
  double distance = std::numeric_limits<double>::infinity();
  int obstacle = -1;                                   // index into World::obstacles()
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();    // outward normal of the surface hit
};

class World {
 public:
  // Throws std::invalid_argument if bounds are empty or a prism is malformed (see make_*).
  World(Bounds bounds, std::vector<Prism> obstacles);
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;
  ~World();

  const Bounds& bounds() const;
  const std::vector<Prism>& obstacles() const;

  // Signed 2-D distance from p to the nearest footprint (negative inside); +inf with none.
  double footprint_distance(const Eigen::Vector2d& p) const;
  // Signed 3-D Euclidean distance to the nearest prism, its height span included (negative
  // inside: minus the depth to the nearest face); +inf with no obstacles.
  double obstacle_distance(const Eigen::Vector3d& p) const;
  // Index of the prism obstacle_distance measures to; -1 with no obstacles.
  int nearest_obstacle(const Eigen::Vector3d& p) const;

  // Nearest surface along origin + t * direction_unit, 0 <= t <= max_range: a prism face (side,
  // top or bottom), the floor or the ceiling (both unbounded planes). An origin inside a prism
  // hits it at distance 0 with normal -direction. kNone when nothing is within max_range.
  RayHit raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction_unit,
                 double max_range) const;
  // True when no prism comes within `radius` of the segment a-b (radius 0: line of sight;
  // touching counts as blocked). Floor and ceiling are not obstacles here.
  bool segment_clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) const;

  // For callers that issue many queries around one place (a camera frame, an S_obs update):
  // indices, ascending, of the obstacles whose footprint comes within `range` of p.
  std::vector<int> obstacles_near(const Eigen::Vector2d& p, double range) const;
  // An obstacle to test rays from one origin against, with a lower bound (m) on how far along
  // any ray from there it begins.
  struct RayCandidate {
    double from_m;
    int obstacle;
  };
  // OBSTACLES (indices) for rays from ORIGIN, nearest first (ties by index).
  std::vector<RayCandidate> ray_candidates(const std::vector<int>& obstacles, const Eigen::Vector3d& origin) const;
  // raycast() against the candidates only (plus floor and ceiling), without the broad phase:
  // exact when they hold every obstacle the ray can reach and come from ray_candidates() for
  // ORIGIN, in its order (or a subsequence of it). The test stops at the first candidate that
  // begins beyond the nearest hit so far.
  RayHit raycast_among(const std::vector<RayCandidate>& candidates, const Eigen::Vector3d& origin,
                       const Eigen::Vector3d& direction_unit, double max_range) const;
  // raycast_among() for COUNT rays from ORIGIN that share the candidates (a camera's block of
  // pixels): hits[r] is raycast_among(candidates, origin, directions[r], max_ranges[r]). A ray
  // of NaN range meets nothing.
  void raycast_among(const std::vector<RayCandidate>& candidates, const Eigen::Vector3d& origin,
                     const Eigen::Vector3d* directions, const double* max_ranges, int count, RayHit* hits) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mpcde::sim
