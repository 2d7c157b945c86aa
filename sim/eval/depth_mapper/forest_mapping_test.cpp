// The mapper against the simulator's truth: a scripted flight through a forest, rendered by the
// simulator's depth camera (noise, dropouts), integrated frame by frame; then the final window
// compared with the world cell by cell.
//
// Definitions, for the cells of the final window (centre c, resolution r):
//   s(c): signed distance from c to the nearest solid (pillars, floor, ceiling), < 0 inside;
//   truly occupied: s(c) <= r sqrt(3) / 2, i.e. the cell may touch a solid;
//   sampled: a noise-free ray of some frame ended in the cell: the camera saw its surface;
//   seen through: a noise-free ray of some frame crossed the cell before ending (or crossed it
//     within the camera's range when it hit nothing).
// Observed region: for recall, the sampled cells; for precision, the cells the mapper marks
// occupied (it marks nothing it did not observe); every cell marked free must have been seen
// through, and must not lie mostly inside a solid (s(c) < -r/2). The ESDF is compared with s(c)
// in free cells within 2 m of a solid whose nearest solid point lies in a sampled cell (no map
// can know a surface nobody saw).
#include "mpcde/eval/forest_flight.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>

using namespace mpcde;
using namespace mpcde::depth_mapper;

namespace {

double solid_distance(const sim::World& world, const Eigen::Vector3d& p) {
  return std::min({world.obstacle_distance(p), p.z() - world.bounds().min.z(),
                   world.bounds().max.z() - p.z()});
}

// The nearest point of a solid to P, outside the solids (the forest holds only cylinders).
Eigen::Vector3d nearest_solid_point(const sim::World& world, const Eigen::Vector3d& p) {
  const bool floor_nearer = p.z() - world.bounds().min.z() < world.bounds().max.z() - p.z();
  Eigen::Vector3d best(p.x(), p.y(), floor_nearer ? world.bounds().min.z() : world.bounds().max.z());
  const int k = world.nearest_obstacle(p);
  if (k < 0) return best;
  const sim::Prism& prism = world.obstacles()[k];
  const Eigen::Vector2d offset = p.head<2>() - prism.center;
  const double n = offset.norm();
  Eigen::Vector3d q;
  q.head<2>() = n > prism.radius ? Eigen::Vector2d(prism.center + offset * (prism.radius / n))
                                 : Eigen::Vector2d(p.head<2>());
  q.z() = std::clamp(p.z(), prism.z_min, prism.z_max);
  return (q - p).norm() < (best - p).norm() ? q : best;
}

// What the noise-free camera saw over the flight, on a grid over the whole world on the map's
// lattice.
struct Observation {
  local_map::GridGeometry grid;
  std::vector<uint8_t> sampled, seen_through;
};

Observation observe(const ForestFlight& flight, double resolution) {
  Observation o;
  const sim::Bounds& b = flight.world().bounds();
  o.grid.resolution = resolution;
  o.grid.origin = (b.min / resolution).array().round() * resolution - 0.5 * resolution;
  o.grid.size = ((b.max - o.grid.origin) / resolution).array().ceil().cast<int>() + 1;
  o.sampled.assign(o.grid.cell_count(), 0);
  o.seen_through.assign(o.grid.cell_count(), 0);
  const sim::Intrinsics k = sim::intrinsics_of(flight.camera());
  for (const auto& sample : flight.samples()) {
    const sim::DepthFrame frame = flight.render_exact(sample);
    const Eigen::Matrix3d rotation = sample.camera_to_world.linear();
    const Eigen::Vector3d origin = sample.camera_to_world.translation();
    for (int v = 0; v < frame.height; ++v) {
      for (int u = 0; u < frame.width; ++u) {
        const double z = frame.depth_m[v * frame.width + u];
        const Eigen::Vector3d ray =
            rotation * Eigen::Vector3d((u + 0.5 - k.cx) / k.fx, (v + 0.5 - k.cy) / k.fy, 1);
        const bool hit = z > 0;
        const Eigen::Vector3d end = origin + (hit ? z : flight.camera().max_range_m) * ray;
        const Eigen::Vector3i end_cell = o.grid.cell_of(end);
        local_map::for_each_cell_on_segment(o.grid, origin, end, [&](const Eigen::Vector3i& cell) {
          if (hit && cell == end_cell) return false;
          o.seen_through[o.grid.index(cell)] = 1;
          return true;
        });
        if (hit && o.grid.contains(end_cell)) o.sampled[o.grid.index(end_cell)] = 1;
      }
    }
  }
  return o;
}

}  // namespace

TEST(ForestMapping, MatchesTheSimulatorsTruth) {
  const ForestFlight flight(11);
  Mapper mapper{MapperSettings{}};
  std::mt19937_64 rng(5);
  for (const auto& sample : flight.samples()) {
    const sim::DepthFrame frame = flight.render(sample, rng);
    mapper.centre_on(sample.body_to_world.translation());
    mapper.integrate(flight.image_of(frame, sample));
  }
  const local_map::LocalMap map = mapper.local_map(0.0);
  const local_map::GridGeometry& g = map.geometry();
  const Observation truth = observe(flight, g.resolution);
  const sim::World& world = flight.world();

  const double touching = g.resolution * std::sqrt(3.0) / 2;
  int64_t occupied = 0, occupied_true = 0, sampled = 0, sampled_found = 0;
  int64_t free = 0, free_unseen = 0, free_in_solid = 0;
  int64_t esdf_cells = 0, esdf_within_cell = 0;
  double esdf_max_error = 0, esdf_error_sum = 0;
  std::vector<Eigen::Vector3d> occupied_centres, free_centres;
  for (int kz = 0; kz < g.size.z(); ++kz) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d c = g.centre_of({i, j, kz});
        const int64_t t = truth.grid.index(truth.grid.cell_of(c));  // the same lattice
        const local_map::CellState state = map.cells()[g.index({i, j, kz})];
        const double s = solid_distance(world, c);
        if (state == local_map::CellState::kOccupied) {
          ++occupied;
          occupied_true += s <= touching;
          occupied_centres.push_back(c);
        }
        if (truth.sampled[t]) {
          ++sampled;
          sampled_found += state == local_map::CellState::kOccupied;
        }
        if (state != local_map::CellState::kFree) continue;
        ++free;
        free_unseen += !truth.seen_through[t];
        free_in_solid += s < -g.resolution / 2;
        if ((i * 7 + j * 3 + kz) % 97 == 0) free_centres.push_back(c);
        if (s > 2.0) continue;
        const Eigen::Vector3d nearest = nearest_solid_point(world, c);
        if (!g.contains(g.cell_of(nearest)) ||
            !truth.sampled[truth.grid.index(truth.grid.cell_of(nearest))]) {
          continue;
        }
        const double error = std::abs(map.obstacle_distance(c).distance - s);
        ++esdf_cells;
        esdf_within_cell += error <= g.resolution + 1e-6;
        esdf_error_sum += error;
        esdf_max_error = std::max(esdf_max_error, error);
      }
    }
  }
  const double precision = double(occupied_true) / occupied;
  const double recall = double(sampled_found) / sampled;
  const double within_cell = double(esdf_within_cell) / esdf_cells;
  std::cout << "occupied cells " << occupied << ", precision " << precision << "; sampled cells "
            << sampled << ", recall " << recall << "; free cells " << free << ", unseen "
            << free_unseen << ", inside solids " << free_in_solid << "; ESDF over " << esdf_cells
            << " cells: mean error " << esdf_error_sum / esdf_cells << " m, max "
            << esdf_max_error << " m, within one cell " << within_cell << "\n";
  EXPECT_GT(occupied, 10000);
  EXPECT_GE(precision, 0.95);
  EXPECT_GE(recall, 0.95);
  EXPECT_GT(free, 100000);
  EXPECT_EQ(free_unseen, 0);    // unknown space is never reported free
  EXPECT_EQ(free_in_solid, 0);
  EXPECT_GT(esdf_cells, 100000);
  EXPECT_GE(within_cell, 0.99);
  EXPECT_LT(esdf_error_sum / esdf_cells, 0.02);
  EXPECT_LE(esdf_max_error, 2 * g.resolution);  // the misses sit next to noise in the map

  // Against the map's own occupied cells the distance field is exact.
  for (const Eigen::Vector3d& c : free_centres) {
    double nearest = INFINITY;
    for (const Eigen::Vector3d& o : occupied_centres) nearest = std::min(nearest, (o - c).norm());
    ASSERT_NEAR(map.obstacle_distance(c).distance, nearest, 1e-5) << c.transpose();
  }
}
