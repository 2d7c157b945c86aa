// One planning cycle as the module runs it, on the depth mapper's default window (10 x 10 x 3 m
// at 0.1 m, 100 x 100 x 31 cells) with four neighbours: exploring (safety profile with its
// horizontal free-distance layers, coverage snapshot over the recent views, twelve fans, the
// default 12 x 64 lattice) and, for comparison, tracking. Also what the shell does once per
// LOCAL_MAP: rebuild the LocalMap (its two distance fields) from the message.
#include "mpcde/yaw_planner/test_support.hpp"
#include "mpcde/yaw_planner/yaw_planner.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

using namespace mpcde;
using namespace mpcde::yaw_planner;
using namespace mpcde::yaw_planner::test_support;

namespace {

const Eigen::Vector3d kStart(0.05, 0.05, 1.25);

// Seen all round up to 2.3 m on the left and 4.5 m ahead; pillars on the right, and in the
// unknown on the left (their faces seen); a floor. Generous: the margin is about 2.1 s.
LocalMap forest_edge() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-4.5, 4.5), y(2.6, 4.5);
  std::vector<Eigen::Vector2d> pillars;
  for (int k = 0; k < 8; ++k) pillars.emplace_back(x(rng), -y(rng));
  for (int k = 0; k < 4; ++k) pillars.emplace_back(x(rng), y(rng));
  return map_of(grid({-4.95, -4.95, -0.05}, {100, 100, 31}), [&](const Eigen::Vector3d& c) {
    if (c.z() < 0.05) return CellState::kOccupied;
    for (const Eigen::Vector2d& p : pillars) {
      if ((c.head<2>() - p).norm() < 0.3) return CellState::kOccupied;
    }
    return c.y() > 2.3 || c.x() > 4.5 ? CellState::kUnknown : CellState::kFree;
  });
}

neighbour_prediction::NeighbourPredictor four_neighbours(int64_t now) {
  auto at = [](double bearing, double distance) -> Eigen::Vector3d {
    return kStart + distance * Eigen::Vector3d(std::cos(bearing), std::sin(bearing), 0);
  };
  return neighbour_prediction::NeighbourPredictor(
      track_list(now, {track(1, track_t::STATUS_ACTIVE, at(0.3, 3), {-0.5, 0, 0}, now - 40000),
                       track(2, track_t::STATUS_ACTIVE, at(-1.2, 2.5), {0, 0.5, 0}, now - 40000),
                       track(3, track_t::STATUS_ACTIVE, at(2.5, 4), {0.3, -0.3, 0}, now - 200000),
                       track(4, track_t::STATUS_UNSEEN, at(1.9, 3.5), {0.5, 0, 0}, now - 800000)}));
}

// Cycles 0.1 s apart, the camera following each plan; the trajectory and the tracks (a
// microsecond to build) are new each cycle as in flight.
void run_cycles(benchmark::State& state, const LocalMap& map, Mode expected) {
  YawPlanner planner{PlannerParams{}};
  int64_t now = 10000000;
  double yaw = 0;
  int off_mode = 0;
  for (auto _ : state) {
    now += 100000;
    const auto trajectory = straight(kStart, {1, 0, 0}, 10, now);
    const auto neighbours = four_neighbours(now);
    PlannerInput input;
    input.now_utime = now;
    input.position = kStart;
    input.measured_yaw = yaw;
    input.map = &map;
    input.trajectory = &trajectory;
    input.speed_limit_mps = 1.0;  // m/s, the trajectory's speed
    input.neighbours = &neighbours;
    const YawPlan plan = planner.plan(input);
    off_mode += plan.mode != expected;
    yaw = plan.yaw[1];
  }
  if (off_mode > 0) state.SkipWithError("the scenario left the mode it measures");
}

void BM_ExploringCycle(benchmark::State& state) {
  static const LocalMap map = forest_edge();
  run_cycles(state, map, Mode::kExploring);
}
BENCHMARK(BM_ExploringCycle)->Unit(benchmark::kMillisecond);

void BM_TrackingCycle(benchmark::State& state) {
  static const LocalMap narrow =
      map_of(grid({-4.95, -4.95, -0.05}, {100, 100, 31}), [](const Eigen::Vector3d& c) {
        if (c.z() < 0.05) return CellState::kOccupied;
        return std::abs(c.y()) < 1 ? CellState::kFree : CellState::kUnknown;
      });
  run_cycles(state, narrow, Mode::kTracking);
}
BENCHMARK(BM_TrackingCycle)->Unit(benchmark::kMillisecond);

void BM_LocalMapFromMessage(benchmark::State& state) {
  static const local_map_t msg = forest_edge().to_message(0);
  for (auto _ : state) {
    benchmark::DoNotOptimize(local_map::LocalMap::from_message(msg, 0.15));
  }
}
BENCHMARK(BM_LocalMapFromMessage)->Unit(benchmark::kMillisecond);

}  // namespace
