#include "mpcde/sim/forest.hpp"

#include "mpcde/sim/portable_random.hpp"
#include "prism_geometry.hpp"

#include <cmath>
#include <stdexcept>

namespace mpcde::sim {
namespace {

using detail::uniform;

void check(const ForestSpec& s) {
  bool ok = s.count >= 0 && s.density_per_m2 >= 0 && s.min_gap >= 0 && s.radius_min > 0 &&
                  s.radius_max >= s.radius_min && (s.region_max.array() > s.region_min.array()).all() &&
                  s.z_max > s.z_min;
  for (const auto& [lo, hi] : s.clear_boxes) ok = ok && (hi.array() >= lo.array()).all();
  if (!ok) throw std::invalid_argument("ForestSpec: malformed (see forest.hpp)");
}

}  // namespace

std::vector<Prism> generate_forest(const ForestSpec& spec, uint64_t seed, const std::vector<Prism>& existing) {
  check(spec);
  const int wanted = spec.count > 0
                         ? spec.count
                         : int(std::lround(spec.density_per_m2 * (spec.region_max - spec.region_min).prod()));
  std::vector<detail::PrismGeom> fixed;
  for (const Prism& p : existing) fixed.push_back(detail::prepare(p));

  std::mt19937_64 rng(seed);
  std::vector<Prism> pillars;
  for (int attempt = 0; attempt < spec.max_attempts && int(pillars.size()) < wanted; ++attempt) {
    // One draw per statement: the evaluation order of function arguments is unspecified.
    const double x = uniform(rng, spec.region_min.x(), spec.region_max.x());
    const double y = uniform(rng, spec.region_min.y(), spec.region_max.y());
    const double r = uniform(rng, spec.radius_min, spec.radius_max);
    const Eigen::Vector2d c(x, y);
    bool fits = true;
    for (const auto& [centre, radius] : spec.keep_out) fits = fits && (c - centre).norm() - r >= radius;
    for (const auto& [lo, hi] : spec.clear_boxes) {
      // The distance from the centre to the box (0 inside it).
      fits = fits && (c - c.cwiseMax(lo).cwiseMin(hi)).norm() >= r;
    }
    for (const Prism& q : pillars) fits = fits && (c - q.center).norm() - r - q.radius >= spec.min_gap;
    for (const auto& g : fixed) fits = fits && detail::footprint_sdf(g, c) - r >= spec.min_gap;
    if (fits) pillars.push_back(make_cylinder(c, r, spec.z_min, spec.z_max));
  }
  return pillars;
}

ForestSpec forest_preset(const std::string& name) {
  ForestSpec spec;
  if (name == "sparse") {
    spec.density_per_m2 = 0.05, spec.min_gap = 1.6;
  } else if (name == "medium") {
    spec.density_per_m2 = 0.10, spec.min_gap = 1.2;
  } else if (name == "dense") {
    spec.density_per_m2 = 0.16, spec.min_gap = 0.9;
  } else {
    throw std::invalid_argument("forest_preset: '" + name + "' is not one of: sparse, medium, dense");
  }
  return spec;
}

}  // namespace mpcde::sim
