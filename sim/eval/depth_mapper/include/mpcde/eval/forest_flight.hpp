// A scripted flight through a seeded simulator forest seen by the simulator's depth camera: the
// truth and the frames that the depth mapper's tests and benchmarks share.
#pragma once

#include "mpcde/depth_mapper/mapper.hpp"

#include "mpcde/depth_image_t.hpp"
#include "mpcde/sim/camera.hpp"
#include "mpcde/sim/world.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <random>
#include <vector>

namespace mpcde::depth_mapper {

struct FlightSample {
  int64_t utime = 0;
  Eigen::Isometry3d body_to_world = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d camera_to_world = Eigen::Isometry3d::Identity();  // optical frame
};

class ForestFlight {
 public:
  // The paper's medium forest (0.1 pillars/m^2, 0.2-0.4 m radii) over 16 m x 16 m, floor z = 0
  // and ceiling z = 3, with a corridor along y = 0 kept clear. The drone flies it from x = -5 to
  // x = 5 at 1 m/s and 1.2 m, its yaw sweeping +-50 deg with a 4 s period, under the default
  // camera (160 x 120, 85 x 58 deg, 0.3-5 m, noise 0.002 d^2, 1 % dropouts) at 15 Hz.
  explicit ForestFlight(uint64_t seed);

  const sim::World& world() const { return world_; }
  const sim::CameraSpec& camera() const { return camera_; }
  const std::vector<FlightSample>& samples() const { return samples_; }

  // The camera's frame from SAMPLE, with noise and dropouts drawn from RNG.
  sim::DepthFrame render(const FlightSample& sample, std::mt19937_64& rng) const;
  // The same without noise or dropouts: where each pixel's ray truly ends (0: nothing in range).
  sim::DepthFrame render_exact(const FlightSample& sample) const;
  // FRAME as the mapper takes it; it points into FRAME, which must outlive it.
  DepthImage image_of(const sim::DepthFrame& frame, const FlightSample& sample) const;
  // FRAME as the simulator publishes it on DEPTH.
  depth_image_t message_of(const sim::DepthFrame& frame, const FlightSample& sample) const;

 private:
  sim::World world_;
  sim::CameraSpec camera_;
  sim::Intrinsics intrinsics_;
  sim::CameraRenderer renderer_, exact_renderer_;
  std::vector<FlightSample> samples_;
};

}  // namespace mpcde::depth_mapper
