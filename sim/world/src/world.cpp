#include "mpcde/sim/world.hpp"

#include "prism_geometry.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpcde::sim {

static_assert(kMaxPolygonVertices == b2_maxPolygonVertices);

namespace {

// Box2D stores floats: its footprints are grown by this margin so that its answers are a
// superset of the exact ones, which are then decided in double precision.
constexpr double kInflate = 1e-3;
// Initial search radius of the distance queries; beyond it they fall back to every obstacle.
constexpr double kSearchRadius = 2.0;
// Rays whose footprint is shorter than this use an AABB query instead of Box2D's ray cast.
constexpr double kShortRay = 1e-3;

constexpr double kInf = std::numeric_limits<double>::infinity();

b2Vec2 b2v(const Eigen::Vector2d& v) { return b2Vec2(float(v.x()), float(v.y())); }

b2AABB box_around(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double margin) {
  b2AABB box;
  box.lowerBound = b2v(lo.array() - margin);
  box.upperBound = b2v(hi.array() + margin);
  return box;
}

int index_of(b2Fixture* fixture) { return int(fixture->GetUserData().pointer); }

// Box2D callbacks that hand each fixture's obstacle index to a function object.
template <class F>
struct QueryAll : b2QueryCallback {
  explicit QueryAll(F f) : visit(f) {}
  bool ReportFixture(b2Fixture* fixture) override {
    visit(index_of(fixture));
    return true;
  }
  F visit;
};

// Every footprint crossing; `visit` returns the ray fraction to clip to (1 to go on unclipped).
template <class F>
struct RayAll : b2RayCastCallback {
  explicit RayAll(F f) : visit(f) {}
  float ReportFixture(b2Fixture* fixture, const b2Vec2&, const b2Vec2&, float) override {
    return visit(index_of(fixture));
  }
  F visit;
};

// The footprint grown by kInflate (edges pushed out, vertices to the new edge intersections).
b2PolygonShape inflated_polygon(const detail::PrismGeom& g) {
  b2Vec2 points[b2_maxPolygonVertices];
  for (int i = 0; i < g.edges; ++i) {
    const Eigen::Vector2d& n_in = g.normal[(i + g.edges - 1) % g.edges];
    const Eigen::Vector2d& n_out = g.normal[i];
    points[i] = b2v(g.vertex[i] + kInflate * (n_in + n_out) / (1 + n_in.dot(n_out)));
  }
  b2PolygonShape shape;
  shape.Set(points, g.edges);
  return shape;
}

}  // namespace

struct World::Impl {
  Bounds bounds;
  std::vector<Prism> obstacles;
  std::vector<detail::PrismGeom> geoms;
  b2World b2{b2Vec2(0, 0)};

  // Smallest sdf(i) over the obstacles, exact: a candidate nearer than the search radius has its
  // AABB inside the query box, so when the best lies within that radius nothing was missed.
  template <class Sdf>
  std::pair<double, int> nearest(const Eigen::Vector2d& p, Sdf sdf) const {
    std::pair<double, int> best{kInf, -1};
    auto visit = [&](int i) {
      const double d = sdf(geoms[i]);
      if (d < best.first || (d == best.first && i < best.second)) best = {d, i};
    };
    QueryAll near(visit);
    b2.QueryAABB(&near, box_around(p, p, kSearchRadius));
    if (best.first > kSearchRadius) {
      for (int i = 0; i < int(geoms.size()); ++i) visit(i);
    }
    return best;
  }

  // The floor or ceiling hit within max_range, or kNone. While obstacles are tested, a kNone
  // hit's distance holds the range left to search; the point is set once the nearest is known.
  RayHit plane_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range) const {
    RayHit hit;
    double t = kInf;
    if (d.z() < 0 && o.z() >= bounds.min.z()) {
      t = (bounds.min.z() - o.z()) / d.z();
      hit.surface = RayHit::Surface::kFloor;
      hit.normal = Eigen::Vector3d::UnitZ();
    } else if (d.z() > 0 && o.z() <= bounds.max.z()) {
      t = (bounds.max.z() - o.z()) / d.z();
      hit.surface = RayHit::Surface::kCeiling;
      hit.normal = -Eigen::Vector3d::UnitZ();
    }
    if (!(t <= max_range)) return RayHit{};
    hit.distance = t;
    return hit;
  }

  // Keeps in `hit` the nearer of it and obstacle i.
  void test(int i, const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit) const {
    double t;
    Eigen::Vector3d n;
    if (!detail::ray_entry(geoms[i], o, d, hit.distance, t, n)) return;
    if (t > hit.distance || (t == hit.distance && hit.surface == RayHit::Surface::kObstacle &&
                             hit.obstacle < i)) {
      return;
    }
    hit.surface = RayHit::Surface::kObstacle;
    hit.distance = t;
    hit.obstacle = i;
    hit.normal = n;
  }

  // The hit as raycast() returns it, once every surface has been tested.
  static void finish(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit& hit) {
    if (hit.surface == RayHit::Surface::kNone) {
      hit = RayHit{};
    } else {
      hit.point = o + hit.distance * d;
    }
  }
};

World::World(Bounds bounds, std::vector<Prism> obstacles) : impl_(std::make_unique<Impl>()) {
  if (!bounds.min.allFinite() || !bounds.max.allFinite() ||
      !(bounds.max.array() > bounds.min.array()).all()) {
    throw std::invalid_argument("World: bounds.max must exceed bounds.min on every axis");
  }
  impl_->bounds = bounds;
  impl_->obstacles = std::move(obstacles);
  b2BodyDef body_def;  // static, at the origin: fixtures carry world coordinates
  b2Body* body = impl_->b2.CreateBody(&body_def);
  for (std::size_t i = 0; i < impl_->obstacles.size(); ++i) {
    const detail::PrismGeom& g = impl_->geoms.emplace_back(detail::prepare(impl_->obstacles[i]));
    b2FixtureDef fixture;
    fixture.userData.pointer = uintptr_t(i);
    b2CircleShape circle;
    b2PolygonShape polygon;
    if (g.cylinder) {
      circle.m_p = b2v(g.center);
      circle.m_radius = float(g.radius + kInflate);
      fixture.shape = &circle;
    } else {
      polygon = inflated_polygon(g);
      fixture.shape = &polygon;
    }
    body->CreateFixture(&fixture);
  }
}

World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;
World::~World() = default;

const Bounds& World::bounds() const { return impl_->bounds; }
const std::vector<Prism>& World::obstacles() const { return impl_->obstacles; }

double World::footprint_distance(const Eigen::Vector2d& p) const {
  return impl_->nearest(p, [&](const detail::PrismGeom& g) { return detail::footprint_sdf(g, p); }).first;
}

double World::obstacle_distance(const Eigen::Vector3d& p) const {
  return impl_->nearest(p.head<2>(), [&](const detail::PrismGeom& g) { return detail::prism_sdf(g, p); }).first;
}

int World::nearest_obstacle(const Eigen::Vector3d& p) const {
  return impl_->nearest(p.head<2>(), [&](const detail::PrismGeom& g) { return detail::prism_sdf(g, p); }).second;
}

RayHit World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction_unit,
                      double max_range) const {
  const Eigen::Vector3d& o = origin;
  const Eigen::Vector3d& d = direction_unit;
  RayHit hit = impl_->plane_hit(o, d, max_range);
  // Obstacles only matter up to the floor or ceiling hit.
  const double reach = std::min(max_range, hit.distance);
  hit.distance = reach;
  auto test = [&](int i) { impl_->test(i, o, d, hit); };

  const Eigen::Vector2d a = o.head<2>(), b = a + reach * d.head<2>();
  if ((b - a).norm() < kShortRay) {
    QueryAll all(test);
    impl_->b2.QueryAABB(&all, box_around(a.cwiseMin(b), a.cwiseMax(b), kInflate));
  } else {
    // Box2D does not report footprints that contain the ray's start, so ask for those apart.
    QueryAll start(test);
    impl_->b2.QueryAABB(&start, box_around(a, a, kInflate));
    RayAll crossings([&](int i) {
      test(i);
      // A nearer hit shortens the rest of the cast (with a margin for Box2D's float fractions).
      return hit.surface == RayHit::Surface::kObstacle ? float(std::min(1.0, hit.distance / reach + 1e-5))
                                                       : 1.0f;
    });
    impl_->b2.RayCast(&crossings, b2v(a), b2v(b));
  }
  Impl::finish(o, d, hit);
  return hit;
}

std::vector<World::RayCandidate> World::ray_candidates(const std::vector<int>& obstacles,
                                                       const Eigen::Vector3d& origin) const {
  std::vector<RayCandidate> out;
  out.reserve(obstacles.size());
  for (int i : obstacles) {
    // A ray's entry point lies on the prism, at least its distance from the origin away; the
    // margin covers the rounding of the entry's own computation.
    out.push_back({std::max(0.0, detail::prism_sdf(impl_->geoms.at(std::size_t(i)), origin) - 1e-9), i});
  }
  std::sort(out.begin(), out.end(), [](const RayCandidate& a, const RayCandidate& b) {
    return a.from_m < b.from_m || (a.from_m == b.from_m && a.obstacle < b.obstacle);
  });
  return out;
}

RayHit World::raycast_among(const std::vector<RayCandidate>& candidates, const Eigen::Vector3d& origin,
                            const Eigen::Vector3d& direction_unit, double max_range) const {
  RayHit hit;
  raycast_among(candidates, origin, &direction_unit, &max_range, 1, &hit);
  return hit;
}

void World::raycast_among(const std::vector<RayCandidate>& candidates, const Eigen::Vector3d& origin,
                          const Eigen::Vector3d* directions, const double* max_ranges, int count,
                          RayHit* hits) const {
  double farthest = 0;  // the most range any ray has left to search
  for (int r = 0; r < count; ++r) {
    hits[r] = impl_->plane_hit(origin, directions[r], max_ranges[r]);
    hits[r].distance = std::min(max_ranges[r], hits[r].distance);
    farthest = std::max(farthest, hits[r].distance);
  }
  // Each ray meets the candidates in their order, as it would alone; a candidate that begins
  // beyond a ray's nearest hit so far cannot be nearer, nor can any after it.
  for (const RayCandidate& c : candidates) {
    if (c.from_m > farthest) break;
    farthest = 0;
    for (int r = 0; r < count; ++r) {
      if (c.from_m <= hits[r].distance) impl_->test(c.obstacle, origin, directions[r], hits[r]);
      farthest = std::max(farthest, hits[r].distance);
    }
  }
  for (int r = 0; r < count; ++r) Impl::finish(origin, directions[r], hits[r]);
}

bool World::segment_clear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) const {
  const Eigen::Vector3d ab = b - a;
  const double length = ab.norm();
  bool clear = true;
  auto test = [&](int i) {
    if (!clear) return;
    const detail::PrismGeom& g = impl_->geoms[i];
    double t;
    Eigen::Vector3d n;
    // An exact crossing test first: it settles radius 0 and spares the search when touching.
    if (length > 0 ? detail::ray_entry(g, a, ab / length, length, t, n) : detail::prism_sdf(g, a) <= 0) {
      clear = false;
    } else if (radius > 0) {
      clear = detail::segment_sdf(g, a, b, radius) > radius;
    }
  };
  QueryAll all(test);
  const Eigen::Vector2d a2 = a.head<2>(), b2 = b.head<2>();
  impl_->b2.QueryAABB(&all, box_around(a2.cwiseMin(b2), a2.cwiseMax(b2), std::max(radius, 0.0) + kInflate));
  return clear;
}

std::vector<int> World::obstacles_near(const Eigen::Vector2d& p, double range) const {
  std::vector<int> found;
  QueryAll all([&](int i) {
    if (detail::footprint_sdf(impl_->geoms[i], p) <= range) found.push_back(i);
  });
  impl_->b2.QueryAABB(&all, box_around(p, p, range + kInflate));
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace mpcde::sim
