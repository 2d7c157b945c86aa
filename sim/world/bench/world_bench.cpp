// Figures for sim/world/README.md: a 40-pillar forest in 16 m x 16 m, cameras at 1.5 m.
#include "mpcde/sim/camera.hpp"
#include "mpcde/sim/forest.hpp"
#include "mpcde/sim/observed_area.hpp"

#include <benchmark/benchmark.h>

#include <cmath>

namespace mpcde::sim {
namespace {

const Bounds kBounds{{-8, -8, 0}, {8, 8, 3}};

World forest40() {
  ForestSpec spec;
  spec.count = 40;
  spec.min_gap = 0.9;
  spec.keep_out = {{Eigen::Vector2d(0, 0), 1.0}};
  return World(kBounds, generate_forest(spec, 1));
}

// Camera poses on a circle around the centre, looking along the tangent, through the forest.
Eigen::Isometry3d pose(int k) {
  const double a = 0.37 * k;
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.linear() = Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  body.translation() = Eigen::Vector3d(3 * std::cos(a), 3 * std::sin(a), 1.5);
  return body * body_to_camera_optical();
}

// `count` other drones, spread 1 to 3.4 m ahead of the camera.
std::vector<DroneBody> drones_ahead(const Eigen::Isometry3d& camera, int count) {
  std::vector<DroneBody> drones;
  for (int n = 0; n < count; ++n) {
    DroneBody d;
    d.id = n + 2;
    d.pose.translation() = camera * Eigen::Vector3d(0.4 * (n - 2), 0.1 * (n - 2), 1.0 + 0.6 * n);
    drones.push_back(d);
  }
  return drones;
}

void BM_Raycast(benchmark::State& state) {
  const World world = forest40();
  std::mt19937_64 rng(1);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * double(rng() >> 11) * 0x1.0p-53; };
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> rays(4096);
  for (auto& [o, d] : rays) {
    o = {u(-7, 7), u(-7, 7), u(0.5, 2.5)};
    const double yaw = u(-M_PI, M_PI), pitch = u(-0.5, 0.5);
    d = {std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch)};
  }
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& [o, d] = rays[k++ % rays.size()];
    benchmark::DoNotOptimize(world.raycast(o, d, 5.0));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Raycast);

void BM_ObstacleDistance(benchmark::State& state) {
  const World world = forest40();
  std::size_t k = 0;
  for (auto _ : state) {
    const double a = 0.01 * double(k++ % 1000);
    benchmark::DoNotOptimize(world.obstacle_distance({6 * std::cos(a), 6 * std::sin(7 * a), 1.5}));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ObstacleDistance);

void BM_SegmentClear(benchmark::State& state) {
  const World world = forest40();
  const double radius = double(state.range(0)) / 100;
  std::size_t k = 0;
  for (auto _ : state) {
    const double a = 0.37 * double(k++ % 1000);
    const Eigen::Vector3d p(3 * std::cos(a), 3 * std::sin(a), 1.5);
    benchmark::DoNotOptimize(world.segment_clear(p, p + Eigen::Vector3d(-std::sin(a), std::cos(a), 0), radius));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_SegmentClear)->Arg(0)->Arg(15);

void BM_DepthFrame160x120(benchmark::State& state) {
  const World world = forest40();
  const CameraRenderer camera{CameraSpec{}};
  std::mt19937_64 rng(1);
  int k = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d p = pose(k++ % 17);
    benchmark::DoNotOptimize(camera.render_depth(world, drones_ahead(p, int(state.range(0))), p, rng));
  }
  state.SetItemsProcessed(state.iterations() * 160 * 120);
}
BENCHMARK(BM_DepthFrame160x120)->ArgName("drones")->Arg(0)->Arg(5)->Unit(benchmark::kMillisecond);

void BM_RgbFrame320x240(benchmark::State& state) {
  const World world = forest40();
  const CameraRenderer camera{CameraSpec{}};
  const Appearance look = Appearance::random(3);
  int k = 0;
  for (auto _ : state) {
    const Eigen::Isometry3d p = pose(k++ % 17);
    benchmark::DoNotOptimize(camera.render_rgb(world, drones_ahead(p, int(state.range(0))), p, look, 320, 240));
  }
  state.SetItemsProcessed(state.iterations() * 320 * 240);
}
BENCHMARK(BM_RgbFrame320x240)->ArgName("drones")->Arg(0)->Arg(5)->Unit(benchmark::kMillisecond);

void BM_ObservedAreaUpdate(benchmark::State& state) {
  const World world = forest40();
  const Intrinsics K = intrinsics_of(CameraSpec{});
  int k = 0;
  for (auto _ : state) {
    ObservedArea s(kBounds);  // fresh each time: the worst case, nothing seen yet
    s.observe(world, pose(k++ % 17), K, 5.0);
    benchmark::DoNotOptimize(s.cells_marked());
  }
}
BENCHMARK(BM_ObservedAreaUpdate)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace mpcde::sim
