// Real-time factor of the batch simulator: six drones with depth and RGB cameras on, flying the
// scripted pilot through the default forest. Reports simulated seconds per wall second.
#include "mpcde/sim/scenario.hpp"
#include "mpcde/sim/simulator.hpp"

#include <benchmark/benchmark.h>

#include <filesystem>

namespace {

void BM_SixDronesBothCameras(benchmark::State& state) {
  const auto scenario = mpcde::sim::load_scenario(
      std::string(MPCDE_SCENARIO_DIR) + "/default.yaml",
      {"duration_s=5", "camera.rgb_rate_hz=" + std::to_string(state.range(0))});
  mpcde::sim::RunOptions options;
  options.out_dir = (std::filesystem::temp_directory_path() / "mpcde_sim_bench").string();
  double simulated = 0;
  for (auto _ : state) {
    const auto result = mpcde::sim::Simulator(scenario, options).run();
    simulated += result["sim_time_s"].get<double>();
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
// RGB at 25 Hz (the paper's detector rate) and off (depth only).
BENCHMARK(BM_SixDronesBothCameras)->Arg(25)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
