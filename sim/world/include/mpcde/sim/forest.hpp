// Seeded random forests of cylindrical pillars: the same seed gives the same forest on every
// machine (std::mt19937_64 with its own conversion to doubles; no <random> distributions).
#pragma once

#include "mpcde/sim/world.hpp"

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace mpcde::sim {

struct ForestSpec {
  int count = 0;                 // pillars to place; 0: round(density_per_m2 * region area)
  double density_per_m2 = 0;
  double radius_min = 0.2, radius_max = 0.4;  // uniform pillar radius
  double min_gap = 1.0;          // free space between neighbouring pillar surfaces (and to `existing`)
  Eigen::Vector2d region_min{-8, -8}, region_max{8, 8};  // where pillar centres are drawn
  std::vector<std::pair<Eigen::Vector2d, double>> keep_out;  // discs (centre, radius) no pillar may touch
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> clear_boxes;  // (min, max) corners: nor these
  double z_min = 0, z_max = 3;
  int max_attempts = 20000;      // random draws before giving up
};

// Pillars drawn one at a time (centre uniform in the region, radius uniform) and kept when they
// respect min_gap to every pillar so far and to `existing`, and stay out of every keep-out disc
// and clear box.
// Returns fewer than asked when max_attempts draws were not enough: the caller reports it.
// Throws std::invalid_argument on a malformed spec (radius_min <= 0, radius_max < radius_min,
// empty region, z_max <= z_min, negative count, density or min_gap, a clear box's max below its
// min).
std::vector<Prism> generate_forest(const ForestSpec& spec, uint64_t seed,
                                   const std::vector<Prism>& existing = {});

// The paper's obstacle conditions over the default 16 m x 16 m region, 0.2-0.4 m pillars:
//   "sparse" 0.05 /m^2 (13 pillars), min_gap 1.6 m
//   "medium" 0.10 /m^2 (26 pillars), min_gap 1.2 m
//   "dense"  0.16 /m^2 (41 pillars), min_gap 0.9 m  (still 3 drone diameters of 0.15 m radius)
// Throws std::invalid_argument on any other name.
ForestSpec forest_preset(const std::string& name);

}  // namespace mpcde::sim
