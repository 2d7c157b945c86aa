// Timings of the depth mapper on the forest flight of the tests (default parameters, 160 x 120
// frames): integrating one frame into a map already built by the frames before it, and
// rebuilding the default window's map from a LOCAL_MAP message with the distance fields each
// consumer needs (the trajectory optimiser queries obstacle_distance, the yaw planner
// free_distance).
#include "mpcde/eval/forest_flight.hpp"

#include <benchmark/benchmark.h>

#include <random>

using namespace mpcde;
using namespace mpcde::depth_mapper;

namespace {

struct RenderedFlight {
  ForestFlight flight{11};
  std::vector<sim::DepthFrame> frames;
  RenderedFlight() {
    std::mt19937_64 rng(5);
    for (const auto& sample : flight.samples()) frames.push_back(flight.render(sample, rng));
  }
};

const RenderedFlight& rendered() {
  static const RenderedFlight flight;
  return flight;
}

// A mapper that integrated the first FRAMES frames of the flight.
Mapper mapper_after(std::size_t frames) {
  const RenderedFlight& r = rendered();
  Mapper mapper{MapperSettings{}};
  for (std::size_t n = 0; n < frames; ++n) {
    mapper.centre_on(r.flight.samples()[n].body_to_world.translation());
    mapper.integrate(r.flight.image_of(r.frames[n], r.flight.samples()[n]));
  }
  return mapper;
}

void BM_IntegrateFrame(benchmark::State& state) {
  const RenderedFlight& r = rendered();
  const std::size_t warm = r.frames.size() / 2;
  Mapper mapper = mapper_after(warm);
  std::size_t n = warm;
  for (auto _ : state) {
    const auto& sample = r.flight.samples()[n];
    mapper.centre_on(sample.body_to_world.translation());
    mapper.integrate(r.flight.image_of(r.frames[n], sample));
    n = n + 1 < r.frames.size() ? n + 1 : warm;
  }
}
BENCHMARK(BM_IntegrateFrame)->Unit(benchmark::kMillisecond);

void BM_EsdfUpdate(benchmark::State& state) {
  const Mapper mapper = mapper_after(rendered().frames.size());
  const local_map::GridGeometry geometry = mapper.window().geometry();
  const std::vector<local_map::CellState> cells = mapper.window().states();
  const Eigen::Vector3d middle = geometry.centre_of(geometry.size / 2);
  for (auto _ : state) {
    const local_map::LocalMap map(geometry, cells, 0.15);
    benchmark::DoNotOptimize(map.obstacle_distance(middle));
    benchmark::DoNotOptimize(map.free_distance(middle));
  }
}
BENCHMARK(BM_EsdfUpdate)->Unit(benchmark::kMillisecond);

void BM_EncodeAndDecodeMessage(benchmark::State& state) {
  const Mapper mapper = mapper_after(rendered().frames.size());
  const local_map::GridGeometry geometry = mapper.window().geometry();
  const std::vector<local_map::CellState> cells = mapper.window().states();
  int64_t bytes = 0;
  for (auto _ : state) {
    const local_map_t msg = encode_local_map(geometry, cells, 0);
    bytes = msg.getEncodedSize();
    benchmark::DoNotOptimize(local_map::LocalMap::from_message(msg, 0.15).cells().size());
  }
  state.counters["message_bytes"] = double(bytes);
}
BENCHMARK(BM_EncodeAndDecodeMessage)->Unit(benchmark::kMillisecond);

// What a consumer pays per LOCAL_MAP: the map from the message, then its first query of the
// field it needs, if any.
enum class FirstQuery { kNone, kObstacleDistance, kFreeDistance };

void from_message_then(benchmark::State& state, FirstQuery query) {
  const Mapper mapper = mapper_after(rendered().frames.size());
  const local_map::GridGeometry geometry = mapper.window().geometry();
  const local_map_t msg = encode_local_map(geometry, mapper.window().states(), 0);
  const Eigen::Vector3d middle = geometry.centre_of(geometry.size / 2);
  for (auto _ : state) {
    const local_map::LocalMap map = local_map::LocalMap::from_message(msg, 0.15);
    if (query == FirstQuery::kObstacleDistance) {
      benchmark::DoNotOptimize(map.obstacle_distance(middle));
    }
    if (query == FirstQuery::kFreeDistance) benchmark::DoNotOptimize(map.free_distance(middle));
    benchmark::DoNotOptimize(map.cells().data());
  }
}
void BM_FromMessage(benchmark::State& state) { from_message_then(state, FirstQuery::kNone); }
void BM_FromMessageObstacleDistance(benchmark::State& state) {
  from_message_then(state, FirstQuery::kObstacleDistance);
}
void BM_FromMessageFreeDistance(benchmark::State& state) {
  from_message_then(state, FirstQuery::kFreeDistance);
}
BENCHMARK(BM_FromMessage)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FromMessageObstacleDistance)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FromMessageFreeDistance)->Unit(benchmark::kMillisecond);

}  // namespace
