// Time per RGB frame at the simulator's default resolution (320 x 240) with the committed model on
// one thread: letterbox, inference, thresholding and NMS, then the 3-D positions; per engine
// (0: portable, 1: OpenCV's DNN). Then the portable engine's time when detectors take turns.
#include "mpcde/detector/box_detector.hpp"
#include "mpcde/detector/localization.hpp"
#include "mpcde/eval/scene_sampler.hpp"

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

namespace {

using namespace mpcde::detector;

void BM_DetectAndLocate(benchmark::State& state) {
  const SceneSpec spec;
  const Scene scene = sample_scene(spec, 31337, 0);
  const mpcde::sim::RgbFrame frame = render_rgb(spec, scene);
  const mpcde::sim::DepthFrame depth = render_depth(spec, scene, 1);
  const mpcde::sim::Intrinsics K = mpcde::sim::intrinsics_of(spec.camera, frame.width, frame.height);
  BoxDetectorConfig config;
  config.model_path = committed_model_path();
  config.engine = state.range(0) == 0 ? "portable" : "opencv";
  BoxDetector detector(config);
  std::size_t found = 0;
  for (auto _ : state) {
    const auto boxes = detector.detect({frame.rgb.data(), frame.width, frame.height});
    const auto drones = locate_all(boxes, {K.width, K.height, K.fx, K.fy, K.cx, K.cy},
                                   {depth.depth_m.data(), depth.width, depth.height}, scene.camera_pose, {});
    found = drones.size();
    benchmark::DoNotOptimize(drones.data());
  }
  state.counters["drones"] = double(found);
  state.counters["visible"] = double(frame.drones.size());
}
BENCHMARK(BM_DetectAndLocate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->Repetitions(10)->ReportAggregatesOnly(true);

// N detectors of the committed model taking frames in turn on one thread, as the drones' do in a
// simulator process: the per-frame time against N = 1 is what their memory costs in the caches.
// (Their images all lie in one place, so the grey bands are written once for all.)
void BM_DetectorsInTurn(benchmark::State& state) {
  const SceneSpec spec;
  const mpcde::sim::RgbFrame frame = render_rgb(spec, sample_scene(spec, 31337, 0));
  BoxDetectorConfig config;
  config.model_path = committed_model_path();
  std::vector<std::unique_ptr<BoxDetector>> detectors;
  for (int k = 0; k < state.range(0); ++k) detectors.push_back(std::make_unique<BoxDetector>(config));
  std::size_t next = 0;
  for (auto _ : state) {
    const auto boxes = detectors[next++ % detectors.size()]->detect({frame.rgb.data(), frame.width, frame.height});
    benchmark::DoNotOptimize(boxes.data());
  }
}
BENCHMARK(BM_DetectorsInTurn)->ArgName("detectors")->Arg(1)->Arg(6)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace
