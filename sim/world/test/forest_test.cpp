#include "mpcde/sim/forest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace mpcde::sim {
namespace {

using Eigen::Vector2d;

TEST(Forest, SameSeedSameForestDifferentSeedDifferent) {
  const ForestSpec spec = forest_preset("medium");
  const auto a = generate_forest(spec, 11), b = generate_forest(spec, 11), c = generate_forest(spec, 12);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].center, b[i].center);
    EXPECT_EQ(a[i].radius, b[i].radius);
  }
  ASSERT_FALSE(c.empty());
  EXPECT_NE(a[0].center, c[0].center);
}

// Pins the draw order and the bits-to-double conversion: any change moves every forest.
TEST(Forest, FirstPillarIsPortable) {
  ForestSpec spec;
  spec.count = 1;
  const auto f = generate_forest(spec, 1);
  ASSERT_EQ(f.size(), 1u);
  std::mt19937_64 rng(1);
  auto next = [&] { return double(rng() >> 11) * 0x1.0p-53; };
  const double x = -8 + 16 * next();
  const double y = -8 + 16 * next();
  const double r = 0.2 + 0.2 * next();
  EXPECT_EQ(f[0].center, Vector2d(x, y));
  EXPECT_EQ(f[0].radius, r);
  EXPECT_EQ(f[0].shape, Prism::Shape::kCylinder);
}

TEST(Forest, GapsKeepOutAndExistingRespected) {
  ForestSpec spec = forest_preset("dense");
  spec.keep_out = {{Vector2d(-6, -6), 1.0}, {Vector2d(6, 6), 1.5}};
  spec.z_min = 0.5;
  spec.z_max = 2.5;
  const std::vector<Prism> existing = {make_box({0, 0}, {6, 0.3}, 0.4, 0, 3)};
  const auto f = generate_forest(spec, 5, existing);
  ASSERT_FALSE(f.empty());
  const World walls(Bounds{{-10, -10, 0}, {10, 10, 3}}, existing);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_GE(f[i].radius, spec.radius_min);
    EXPECT_LE(f[i].radius, spec.radius_max);
    EXPECT_TRUE((f[i].center.array() >= spec.region_min.array()).all());
    EXPECT_TRUE((f[i].center.array() <= spec.region_max.array()).all());
    EXPECT_EQ(f[i].z_min, 0.5);
    EXPECT_EQ(f[i].z_max, 2.5);
    for (const auto& [c, r] : spec.keep_out) EXPECT_GE((f[i].center - c).norm() - f[i].radius, r);
    EXPECT_GE(walls.footprint_distance(f[i].center) - f[i].radius, spec.min_gap);
    for (std::size_t j = 0; j < i; ++j) {
      EXPECT_GE((f[i].center - f[j].center).norm() - f[i].radius - f[j].radius, spec.min_gap);
    }
  }
}

TEST(Forest, ClearBoxesStayFree) {
  ForestSpec spec = forest_preset("dense");
  spec.clear_boxes = {{Vector2d(-8, -1.5), Vector2d(8, 1.5)}, {Vector2d(2, -8), Vector2d(3, 8)}};
  const auto f = generate_forest(spec, 7);
  ASSERT_GT(f.size(), 10u);
  // Measured by the world's own geometry, the boxes as obstacles.
  const World boxes(Bounds{{-10, -10, 0}, {10, 10, 3}},
                    {make_box({0, 0}, {16, 3}, 0, 0, 3), make_box({2.5, 0}, {1, 16}, 0, 0, 3)});
  for (const Prism& p : f) EXPECT_GE(boxes.footprint_distance(p.center), p.radius - 1e-9);
  spec.clear_boxes = {{Vector2d(1, 0), Vector2d(0, 1)}};
  EXPECT_THROW(generate_forest(spec, 7), std::invalid_argument);
}

TEST(Forest, PresetDensities) {
  const double area = 16.0 * 16.0;
  double previous_gap = 1e9;
  for (const auto& [name, density] : {std::pair{"sparse", 0.05}, {"medium", 0.10}, {"dense", 0.16}}) {
    const ForestSpec spec = forest_preset(name);
    EXPECT_EQ(spec.density_per_m2, density);
    EXPECT_LT(spec.min_gap, previous_gap);
    EXPECT_GT(spec.min_gap, 2 * 0.15);  // a 0.15 m drone fits between any two pillars
    previous_gap = spec.min_gap;
    for (uint64_t seed = 1; seed <= 3; ++seed) {
      EXPECT_EQ(int(generate_forest(spec, seed).size()), int(std::lround(density * area))) << name;
    }
  }
  EXPECT_THROW(forest_preset("jungle"), std::invalid_argument);
}

TEST(Forest, GivesUpAfterMaxAttempts) {
  ForestSpec spec;
  spec.count = 500;  // far more than fit in 4 m x 4 m with 1 m gaps
  spec.region_min = {0, 0};
  spec.region_max = {4, 4};
  spec.max_attempts = 3000;
  const auto f = generate_forest(spec, 2);
  EXPECT_GT(f.size(), 3u);
  EXPECT_LT(f.size(), 20u);
  spec.radius_min = 0;
  EXPECT_THROW(generate_forest(spec, 2), std::invalid_argument);
}

}  // namespace
}  // namespace mpcde::sim
