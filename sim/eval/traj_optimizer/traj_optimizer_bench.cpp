// One replan as the module runs it: guide path, MINCO optimisation with the obstacle term and
// four neighbour terms, dense check, on a cycle of random dense forests seen through the depth
// mapper's LocalMap (0.1 m cells, unknown beyond 6 m). Each repetition is one replan, so the
// repetition statistics are the distribution of replan times (median, p99).
#include "mpcde/traj_optimizer/local_map_field.hpp"
#include "mpcde/traj_optimizer/trajectory_planner.hpp"

#include "mpcde/local_map/local_map.hpp"
#include "mpcde/sim/forest.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

using namespace mpcde::traj_optimizer;

namespace {

struct Problem {
  std::unique_ptr<LocalMapField> map;
  PlanRequest request;
};

// The depth mapper's 10 m x 10 m x 3 m window around the drone: pillars occupied, the rest
// observed free up to 6 m ahead and unknown beyond.
std::unique_ptr<LocalMapField> rasterise(const std::vector<mpcde::sim::Prism>& pillars) {
  using mpcde::local_map::CellState;
  mpcde::local_map::GridGeometry g;
  g.origin = Eigen::Vector3d(-2, -5, 0);
  g.resolution = 0.1;
  g.size = Eigen::Vector3i(100, 100, 30);
  std::vector<CellState> cells(std::size_t(g.cell_count()), CellState::kFree);
  for (int k = 0; k < g.size.z(); ++k) {
    for (int j = 0; j < g.size.y(); ++j) {
      for (int i = 0; i < g.size.x(); ++i) {
        const Eigen::Vector3d c = g.centre_of({i, j, k});
        CellState& cell = cells[std::size_t(g.index({i, j, k}))];
        if (c.x() > 6) cell = CellState::kUnknown;
        for (const auto& p : pillars) {
          if ((c.head<2>() - p.center).norm() <= p.radius) cell = CellState::kOccupied;
        }
      }
    }
  }
  return std::make_unique<LocalMapField>(mpcde::local_map::encode_local_map(g, cells, 0));
}

std::vector<Problem> make_problems() {
  std::vector<Problem> problems;
  for (uint64_t seed = 1; seed <= 16; ++seed) {
    mpcde::sim::ForestSpec spec = mpcde::sim::forest_preset("dense");
    spec.count = 0;
    spec.region_min = Eigen::Vector2d(1, -5);
    spec.region_max = Eigen::Vector2d(9, 5);
    spec.keep_out = {{Eigen::Vector2d(0, 0), 1.0}};
    Problem problem;
    problem.map = rasterise(mpcde::sim::generate_forest(spec, seed));
    PlanRequest& r = problem.request;
    r.start.position = Eigen::Vector3d(0, 0, 1);
    r.start.velocity = Eigen::Vector3d(1.0, 0, 0);
    r.goal = Eigen::Vector3d(10, 0, 1);  // beyond the window: the planner heads for its edge
    r.max_velocity = 1.5;
    r.max_acceleration = 2.0;
    r.map = problem.map.get();
    // Four tracked neighbours crossing the corridor, as the tracker predicts them (1.2 s cap).
    for (int i = 0; i < 4; ++i) {
      const double side = i % 2 ? 1.0 : -1.0;
      r.neighbours.push_back(PredictedNeighbour::constant_velocity(
          Eigen::Vector3d(1.5 + 1.5 * i, 2.5 * side, 1.0 + 0.2 * i), Eigen::Vector3d(0, -side, 0),
          -0.05, 1.2, i == 3 ? 0.84 : 0.7));
    }
    problems.push_back(std::move(problem));
  }
  return problems;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::size_t(std::floor(q * double(v.size() - 1)))];
}

void BM_Replan(benchmark::State& state) {
  static const std::vector<Problem> problems = make_problems();
  static TrajectoryPlanner planner{PlannerParams{}};
  static std::size_t next = 0;
  for (auto _ : state) {
    const PlanResult result = planner.plan(problems[next++ % problems.size()].request);
    benchmark::DoNotOptimize(result.trajectory);
    state.counters["stopping"] = is_stop(result.outcome);
    state.counters["iterations"] = result.iterations;
  }
}
BENCHMARK(BM_Replan)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->Repetitions(400)
    ->ReportAggregatesOnly(true)
    ->ComputeStatistics("p99", [](const std::vector<double>& v) { return quantile(v, 0.99); })
    ->ComputeStatistics("max", [](const std::vector<double>& v) { return quantile(v, 1.0); });

}  // namespace
