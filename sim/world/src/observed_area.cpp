#include "mpcde/sim/observed_area.hpp"

#include "prism_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpcde::sim {

ObservedArea::ObservedArea(const Bounds& bounds, double cell_m) : origin_(bounds.min.head<2>()), cell_m_(cell_m) {
  const Eigen::Vector2d size = bounds.max.head<2>() - bounds.min.head<2>();
  if (!(cell_m > 0) || !(size.minCoeff() > 0) || !size.allFinite()) {
    throw std::invalid_argument("ObservedArea: need non-empty bounds and cell_m > 0");
  }
  nx_ = int(std::ceil(size.x() / cell_m - 1e-9));  // tolerance: 16 / 0.1 must stay 160
  ny_ = int(std::ceil(size.y() / cell_m - 1e-9));
  seen_.assign(std::size_t(nx_) * ny_, 0);
}

void ObservedArea::observe(const World& world, const Eigen::Isometry3d& camera_pose, const Intrinsics& intrinsics,
                           double max_range_m, std::vector<Eigen::Vector2i>* newly_seen) {
  const Eigen::Vector3d p = camera_pose.translation();
  Eigen::Vector2d heading = camera_pose.linear().col(2).head<2>();
  if (heading.norm() < 1e-9 || !(max_range_m > 0)) return;
  heading.normalize();
  const double cos_half = std::cos(std::atan(0.5 * intrinsics.width / intrinsics.fx));

  const std::vector<int> near_ids = world.obstacles_near(p.head<2>(), max_range_m);
  const std::vector<World::RayCandidate> near = world.ray_candidates(near_ids, p);
  std::vector<detail::PrismGeom> footprints;
  for (int k : near_ids) footprints.push_back(detail::prepare(world.obstacles()[k]));

  auto cell_range = [&](double centre, double lo, int n) {
    const int a = int(std::floor((centre - max_range_m - lo) / cell_m_));
    const int b = int(std::floor((centre + max_range_m - lo) / cell_m_));
    return std::pair{std::max(a, 0), std::min(b, n - 1)};
  };
  const auto [x0, x1] = cell_range(p.x(), origin_.x(), nx_);
  const auto [y0, y1] = cell_range(p.y(), origin_.y(), ny_);
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      uint8_t& seen = seen_[std::size_t(iy) * nx_ + ix];
      if (seen) continue;  // the union only grows: spare the line-of-sight test
      const Eigen::Vector2d c = origin_ + cell_m_ * Eigen::Vector2d(ix + 0.5, iy + 0.5);
      const Eigen::Vector2d v = c - p.head<2>();
      const double distance = v.norm();
      if (distance > max_range_m || v.dot(heading) < distance * cos_half) continue;
      if (std::any_of(footprints.begin(), footprints.end(),
                      [&](const detail::PrismGeom& g) { return detail::footprint_sdf(g, c) <= 0; })) {
        continue;
      }
      if (distance > 0) {
        const Eigen::Vector3d direction(v.x() / distance, v.y() / distance, 0);
        if (world.raycast_among(near, p, direction, distance).surface == RayHit::Surface::kObstacle) continue;
      }
      seen = 1;
      ++marked_;
      if (newly_seen) newly_seen->emplace_back(ix, iy);
    }
  }
}

double ObservedArea::area_m2() const { return marked_ * cell_m_ * cell_m_; }
int ObservedArea::cells_marked() const { return marked_; }
double ObservedArea::cell_m() const { return cell_m_; }

}  // namespace mpcde::sim
