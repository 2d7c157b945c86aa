// Cost of one tracker update with 10 confirmed tracks and 10 detections (one of each target).
#include "mpcde/tracker/neighbour_tracker.hpp"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace {

using namespace mpcde::tracker;

void BM_UpdateTenTracksTenDetections(benchmark::State& state) {
  constexpr int kTargets = 10;
  constexpr int kFramesPerLap = 256;  // the targets circle, so the frames can be made beforehand
  constexpr int64_t kFrameUs = 40000;
  std::mt19937_64 rng(1);
  std::normal_distribution<> noise(0, 0.05);
  std::vector<std::vector<Measurement>> frames;
  for (int k = 0; k < kFramesPerLap; ++k) {
    std::vector<Measurement> detections;
    for (int i = 0; i < kTargets; ++i) {
      const double phase = i + 2 * M_PI * k / kFramesPerLap;
      const Eigen::Vector3d p(2.0 * i + 0.5 * std::cos(phase), 0.5 * std::sin(phase), 1.5);
      detections.push_back({p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)),
                            Eigen::Matrix3d::Identity() * 0.0025});
    }
    std::shuffle(detections.begin(), detections.end(), rng);  // in no particular order
    frames.push_back(detections);
  }

  NeighbourTracker tracker{TrackerConfig{}};
  int64_t utime = 0;
  std::size_t next = 0;
  for (; next < 25; ++next, utime += kFrameUs) tracker.update(utime, frames[next % kFramesPerLap]);
  for (auto _ : state) {
    tracker.update(utime, frames[next % kFramesPerLap]);
    utime += kFrameUs;
    ++next;
  }
  if (tracker.tracks().size() != std::size_t(kTargets)) state.SkipWithError("tracks were lost");
}
BENCHMARK(BM_UpdateTenTracksTenDetections);

}  // namespace
