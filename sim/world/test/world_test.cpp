#include "mpcde/sim/forest.hpp"
#include "mpcde/sim/world.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <random>

namespace mpcde::sim {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Surface = RayHit::Surface;

const Bounds kBounds{{-10, -10, 0}, {10, 10, 3}};

TEST(Prism, PolygonWindingAndValidation) {
  // Clockwise square: reordered counter-clockwise.
  const Prism p = make_polygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}}, 0, 1);
  double twice_area = 0;
  for (int i = 0; i < 4; ++i) {
    const Vector2d a = p.vertices[i], b = p.vertices[(i + 1) % 4];
    twice_area += a.x() * b.y() - a.y() * b.x();
  }
  EXPECT_NEAR(twice_area, 2.0, 1e-12);
  EXPECT_TRUE(p.center.isApprox(Vector2d(0.5, 0.5)));
  EXPECT_NEAR(p.radius, std::sqrt(0.5), 1e-12);

  EXPECT_THROW(make_polygon({{0, 0}, {1, 0}}, 0, 1), std::invalid_argument);                        // < 3
  EXPECT_THROW(make_polygon({{0, 0}, {2, 0}, {1, 0.2}, {2, 2}, {0, 2}}, 0, 1), std::invalid_argument);  // concave
  EXPECT_THROW(make_polygon({{0, 0}, {1, 0}, {2, 0}, {1, 1}}, 0, 1), std::invalid_argument);          // collinear
  EXPECT_THROW(make_polygon({{0, 0}, {1, 0}, {1, 1}}, 1, 1), std::invalid_argument);                  // flat
  std::vector<Vector2d> nine;
  for (int i = 0; i < 9; ++i) nine.emplace_back(std::cos(2 * M_PI * i / 9), std::sin(2 * M_PI * i / 9));
  EXPECT_THROW(make_polygon(nine, 0, 1), std::invalid_argument);
  nine.pop_back();
  EXPECT_NO_THROW(make_polygon(nine, 0, 1));
  // A pentagram turns left at every vertex but winds twice.
  std::vector<Vector2d> star;
  for (int i = 0; i < 5; ++i) star.emplace_back(std::cos(4 * M_PI * i / 5), std::sin(4 * M_PI * i / 5));
  EXPECT_THROW(make_polygon(star, 0, 1), std::invalid_argument);
  EXPECT_THROW(make_cylinder({0, 0}, 0, 0, 1), std::invalid_argument);
}

TEST(World, CylinderDistances) {
  const World w(kBounds, {make_cylinder({0, 0}, 0.5, 0, 2)});
  EXPECT_NEAR(w.footprint_distance({2, 0}), 1.5, 1e-12);
  EXPECT_NEAR(w.footprint_distance({0.2, 0}), -0.3, 1e-12);
  EXPECT_NEAR(w.obstacle_distance({0, 2, 1}), 1.5, 1e-12);        // beside
  EXPECT_NEAR(w.obstacle_distance({0, 0, 2.5}), 0.5, 1e-12);      // above the top
  EXPECT_NEAR(w.obstacle_distance({2, 0, 3}), std::hypot(1.5, 1.0), 1e-12);  // past the rim
  EXPECT_NEAR(w.obstacle_distance({0.3, 0, 1}), -0.2, 1e-12);     // inside: depth to the side
  EXPECT_NEAR(w.obstacle_distance({0, 0, 1.9}), -0.1, 1e-12);     // inside: depth to the top
  EXPECT_NEAR(w.obstacle_distance({9, 0, 1}), 8.5, 1e-12);        // beyond the search radius
  EXPECT_EQ(w.nearest_obstacle({9, 0, 1}), 0);
}

TEST(World, RotatedBoxDistances) {
  const double yaw = M_PI / 6;
  const Vector2d c(1, 1);
  const World w(kBounds, {make_box(c, {2, 1}, yaw, 0, 2)});
  const Eigen::Rotation2Dd R(yaw);
  auto at = [&](double x, double y) { return Vector2d(c + R * Vector2d(x, y)); };
  EXPECT_NEAR(w.footprint_distance(at(1.5, 0)), 0.5, 1e-12);                 // off the short side
  EXPECT_NEAR(w.footprint_distance(at(0, -0.9)), 0.4, 1e-12);                // off the long side
  EXPECT_NEAR(w.footprint_distance(at(1.5, 1.0)), std::hypot(0.5, 0.5), 1e-12);  // off a corner
  EXPECT_NEAR(w.footprint_distance(at(0.2, 0.1)), -0.4, 1e-12);              // inside
  const Vector2d corner = at(1.3, 0.9);
  EXPECT_NEAR(w.obstacle_distance({corner.x(), corner.y(), 3}), std::sqrt(0.09 + 0.16 + 1.0), 1e-12);
}

TEST(World, NearestOfSeveralAndEmpty) {
  const World w(kBounds, {make_cylinder({-3, 0}, 0.5, 0, 3), make_cylinder({3, 0}, 0.5, 0, 3),
                          make_box({0, 4}, {1, 1}, 0, 0, 3)});
  EXPECT_EQ(w.nearest_obstacle({2, 0, 1}), 1);
  EXPECT_EQ(w.nearest_obstacle({0, 3, 1}), 2);
  EXPECT_NEAR(w.obstacle_distance({0, 3, 1}), 0.5, 1e-12);
  const World empty(kBounds, {});
  EXPECT_TRUE(std::isinf(empty.obstacle_distance({0, 0, 1})));
  EXPECT_TRUE(std::isinf(empty.footprint_distance({0, 0})));
  EXPECT_EQ(empty.nearest_obstacle({0, 0, 1}), -1);
}

TEST(World, RayHitsPillarFace) {
  const World w(kBounds, {make_cylinder({3, 0}, 0.5, 0, 3), make_box({0, 5}, {4, 1}, 0, 0, 3)});
  const RayHit h = w.raycast({0, 0, 1}, {1, 0, 0}, 10);
  ASSERT_EQ(h.surface, Surface::kObstacle);
  EXPECT_EQ(h.obstacle, 0);
  EXPECT_NEAR(h.distance, 2.5, 1e-12);
  EXPECT_TRUE(h.point.isApprox(Vector3d(2.5, 0, 1)));
  EXPECT_TRUE(h.normal.isApprox(Vector3d(-1, 0, 0)));
  // Off-centre: the normal is radial at the hit point.
  const Vector3d d = Vector3d(1, 0.1, 0).normalized();
  const RayHit g = w.raycast({0, 0, 1}, d, 10);
  ASSERT_EQ(g.surface, Surface::kObstacle);
  EXPECT_NEAR((g.point.head<2>() - Vector2d(3, 0)).norm(), 0.5, 1e-12);
  EXPECT_TRUE(g.normal.isApprox(Vector3d(g.point.x() - 3, g.point.y(), 0) / 0.5));
  // Oblique onto the wall's face y = 4.5.
  const Vector3d up_left = Vector3d(0.3, 1, 0).normalized();
  const RayHit f = w.raycast({0, 0, 1}, up_left, 10);
  ASSERT_EQ(f.surface, Surface::kObstacle);
  EXPECT_EQ(f.obstacle, 1);
  EXPECT_NEAR(f.distance, 4.5 / up_left.y(), 1e-12);
  EXPECT_TRUE(f.normal.isApprox(Vector3d(0, -1, 0)));
  // Out of range: nothing.
  const RayHit none = w.raycast({0, 0, 1}, {1, 0, 0}, 2.0);
  EXPECT_EQ(none.surface, Surface::kNone);
  EXPECT_TRUE(std::isinf(none.distance));
}

TEST(World, RayPassesOverShortPrismToFloor) {
  const World w(kBounds, {make_box({1, 0}, {0.5, 0.5}, 0, 0, 0.5)});
  const Vector3d d = Vector3d(4, 0, -1).normalized();  // crosses x = 1.25 at z = 0.69
  const RayHit h = w.raycast({0, 0, 1}, d, 10);
  ASSERT_EQ(h.surface, Surface::kFloor);
  EXPECT_NEAR(h.distance, std::sqrt(17.0), 1e-12);
  EXPECT_TRUE(h.point.isApprox(Vector3d(4, 0, 0)));
  EXPECT_TRUE(h.normal.isApprox(Vector3d(0, 0, 1)));
  // A steeper ray comes down on its top face.
  const Vector3d steep = Vector3d(1, 0, -0.5).normalized();
  const RayHit top = w.raycast({0, 0, 1}, steep, 10);
  ASSERT_EQ(top.surface, Surface::kObstacle);
  EXPECT_TRUE(top.point.isApprox(Vector3d(1, 0, 0.5)));
  EXPECT_TRUE(top.normal.isApprox(Vector3d(0, 0, 1)));
}

TEST(World, CeilingHit) {
  const World w(kBounds, {});
  const RayHit h = w.raycast({0, 0, 1}, {0.6, 0, 0.8}, 10);
  ASSERT_EQ(h.surface, Surface::kCeiling);
  EXPECT_NEAR(h.distance, 2.5, 1e-12);
  EXPECT_TRUE(h.point.isApprox(Vector3d(1.5, 0, 3)));
  EXPECT_TRUE(h.normal.isApprox(Vector3d(0, 0, -1)));
}

TEST(World, VerticalRays) {
  const World w(kBounds, {make_box({0, 0}, {1, 1}, 0, 0, 1), make_cylinder({3, 0}, 0.5, 0, 3)});
  const RayHit onto_top = w.raycast({0.2, 0.1, 2}, {0, 0, -1}, 10);
  ASSERT_EQ(onto_top.surface, Surface::kObstacle);
  EXPECT_NEAR(onto_top.distance, 1.0, 1e-12);
  EXPECT_TRUE(onto_top.normal.isApprox(Vector3d(0, 0, 1)));
  const RayHit floor = w.raycast({1, 1, 2}, {0, 0, -1}, 10);
  EXPECT_EQ(floor.surface, Surface::kFloor);
  EXPECT_NEAR(floor.distance, 2.0, 1e-12);
  const RayHit ceiling = w.raycast({0.2, 0.1, 2}, {0, 0, 1}, 10);
  EXPECT_EQ(ceiling.surface, Surface::kCeiling);
  EXPECT_NEAR(ceiling.distance, 1.0, 1e-12);
  const RayHit inside = w.raycast({3.1, 0, 1}, {0, 0, 1}, 10);
  EXPECT_EQ(inside.surface, Surface::kObstacle);
  EXPECT_EQ(inside.obstacle, 1);
  EXPECT_EQ(inside.distance, 0.0);
}

// Box2D's broad phase must not lose hits: compare with testing every obstacle.
TEST(World, RaycastAgreesWithExhaustiveSearch) {
  ForestSpec spec = forest_preset("dense");
  const std::vector<Prism> forest = generate_forest(spec, 7, {make_box({0, 0}, {3, 0.2}, 0.3, 0, 1.2)});
  std::vector<Prism> all = forest;
  all.push_back(make_box({0, 0}, {3, 0.2}, 0.3, 0, 1.2));
  const World w(kBounds, all);
  std::vector<int> every(all.size());
  std::iota(every.begin(), every.end(), 0);
  std::mt19937_64 rng(3);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * double(rng() >> 11) * 0x1.0p-53; };
  int obstacle_hits = 0;
  for (int n = 0; n < 3000; ++n) {
    const double x = u(-8, 8), y = u(-8, 8), z = u(0.1, 2.9);
    const double yaw = u(-M_PI, M_PI), pitch = u(-0.6, 0.6);
    const Vector3d o(x, y, z);
    const Vector3d d(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    const RayHit a = w.raycast(o, d, 8), b = w.raycast_among(w.ray_candidates(every, o), o, d, 8);
    ASSERT_EQ(a.surface, b.surface) << n;
    ASSERT_EQ(a.obstacle, b.obstacle) << n;
    if (a.surface != Surface::kNone) {
      ASSERT_NEAR(a.distance, b.distance, 1e-12) << n;
    }
    obstacle_hits += a.surface == Surface::kObstacle;
  }
  EXPECT_GT(obstacle_hits, 500);
}

// A block of rays from one origin, cast together, each with its own range: every ray's hit is
// the one raycast() finds for it alone (the candidates end for one ray while others go on), and
// exactly what raycast_among() gives it alone.
TEST(World, RaysCastTogetherHitWhatEachHitsAlone) {
  const World w(kBounds, generate_forest(forest_preset("dense"), 11, {}));
  std::mt19937_64 rng(5);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * double(rng() >> 11) * 0x1.0p-53; };
  int obstacle_hits = 0, other = 0;
  for (int block = 0; block < 200; ++block) {
    Vector3d o(u(-8, 8), u(-8, 8), u(0.1, 2.9));
    if (block == 0) o.head<2>() = w.obstacles()[0].center;  // inside a trunk
    const double yaw = u(-M_PI, M_PI);
    constexpr int kRays = 16;
    std::vector<Vector3d> d(kRays);
    std::vector<double> range(kRays);
    for (int r = 0; r < kRays; ++r) {
      const double a = yaw + 0.02 * r, pitch = u(-0.6, 0.6);
      d[r] = Vector3d(std::cos(pitch) * std::cos(a), std::cos(pitch) * std::sin(a), std::sin(pitch));
      range[r] = r == 1 ? 0 : r % 3 == 0 ? 0.5 : u(1, 12);  // some end before the nearest trunk
    }
    const std::vector<World::RayCandidate> candidates = w.ray_candidates(w.obstacles_near(o.head<2>(), 12), o);
    std::vector<RayHit> together(kRays);
    w.raycast_among(candidates, o, d.data(), range.data(), kRays, together.data());
    for (int r = 0; r < kRays; ++r) {
      const RayHit alone = w.raycast(o, d[r], range[r]), among = w.raycast_among(candidates, o, d[r], range[r]);
      ASSERT_EQ(alone.surface, together[r].surface) << block << " " << r;
      ASSERT_EQ(alone.obstacle, together[r].obstacle) << block << " " << r;
      ASSERT_EQ(among.surface, together[r].surface) << block << " " << r;
      ASSERT_EQ(among.obstacle, together[r].obstacle) << block << " " << r;
      ASSERT_EQ(among.distance, together[r].distance) << block << " " << r;
      ASSERT_EQ(among.point, together[r].point) << block << " " << r;
      ASSERT_EQ(among.normal, together[r].normal) << block << " " << r;
      if (alone.surface == Surface::kNone) continue;
      ASSERT_NEAR(alone.distance, together[r].distance, 1e-12) << block << " " << r;
      ASSERT_LE((alone.point - together[r].point).norm(), 1e-12) << block << " " << r;
      ASSERT_LE((alone.normal - together[r].normal).norm(), 1e-12) << block << " " << r;
      (alone.surface == Surface::kObstacle ? obstacle_hits : other) += 1;
    }
  }
  EXPECT_GT(obstacle_hits, 300);
  EXPECT_GT(other, 300);
}

TEST(World, SegmentClear) {
  const World w(kBounds, {make_cylinder({0, 0}, 0.5, 0, 2)});
  EXPECT_FALSE(w.segment_clear({-2, 0, 1}, {2, 0, 1}, 0));   // through the pillar
  EXPECT_TRUE(w.segment_clear({-2, 1, 1}, {2, 1, 1}, 0));    // 0.5 m beside it
  EXPECT_TRUE(w.segment_clear({-2, 1, 1}, {2, 1, 1}, 0.45));
  EXPECT_FALSE(w.segment_clear({-2, 1, 1}, {2, 1, 1}, 0.55));
  EXPECT_TRUE(w.segment_clear({-2, 0, 2.5}, {2, 0, 2.5}, 0.45));  // over the top
  EXPECT_FALSE(w.segment_clear({-2, 0, 2.5}, {2, 0, 2.5}, 0.55));
  // Past the rim: sqrt(0.5^2 + 0.5^2) = 0.707 m away.
  EXPECT_TRUE(w.segment_clear({-2, 1, 2.5}, {2, 1, 2.5}, 0.70));
  EXPECT_FALSE(w.segment_clear({-2, 1, 2.5}, {2, 1, 2.5}, 0.72));
  EXPECT_FALSE(w.segment_clear({0, 0, 1}, {0, 0, 1}, 0));    // a point inside
  EXPECT_FALSE(w.segment_clear({-2, 0, 1}, {-0.6, 0, 1}, 0.2));  // ends 0.1 m short
  EXPECT_TRUE(w.segment_clear({-2, 0, 1}, {-0.6, 0, 1}, 0.05));
}

TEST(World, MoveAndValidate) {
  World a(kBounds, {make_cylinder({0, 0}, 0.5, 0, 2)});
  World b = std::move(a);
  EXPECT_EQ(b.obstacles().size(), 1u);
  EXPECT_NEAR(b.footprint_distance({1, 0}), 0.5, 1e-12);
  EXPECT_THROW(World(Bounds{{0, 0, 0}, {1, 1, 0}}, {}), std::invalid_argument);
  Prism bad = make_cylinder({0, 0}, 0.5, 0, 2);
  bad.radius = -1;
  EXPECT_THROW(World(kBounds, {bad}), std::invalid_argument);
}

}  // namespace
}  // namespace mpcde::sim
