#include "mpcde/eval/forest_flight.hpp"

#include "mpcde/runtime/messages.hpp"
#include "mpcde/sim/forest.hpp"

#include <cmath>

namespace mpcde::depth_mapper {
namespace {

constexpr double kStartX = -5, kEndX = 5, kHeight = 1.2, kSpeed = 1.0;
constexpr double kYawAmplitude = 50 * M_PI / 180, kYawPeriod = 4.0, kFrameRate = 15;

sim::World make_forest(uint64_t seed) {
  sim::ForestSpec spec = sim::forest_preset("medium");
  for (double x = kStartX - 1; x <= kEndX + 1; x += 0.5) spec.keep_out.push_back({{x, 0.0}, 0.6});
  sim::Bounds bounds;
  bounds.min = Eigen::Vector3d(-12, -12, 0);
  bounds.max = Eigen::Vector3d(12, 12, 3);
  return sim::World(bounds, sim::generate_forest(spec, seed));
}

sim::CameraSpec exact(sim::CameraSpec spec) {
  spec.depth_noise_per_m2 = 0;
  spec.dropout_probability = 0;
  return spec;
}

}  // namespace

ForestFlight::ForestFlight(uint64_t seed)
    : world_(make_forest(seed)),
      intrinsics_(sim::intrinsics_of(camera_)),
      renderer_(camera_),
      exact_renderer_(exact(camera_)) {
  const Eigen::Isometry3d body_to_camera = sim::body_to_camera_optical();
  const int frames = int(std::floor((kEndX - kStartX) / kSpeed * kFrameRate)) + 1;
  for (int n = 0; n < frames; ++n) {
    const double t = n / kFrameRate;
    FlightSample s;
    s.utime = seconds_to_utime(t);
    s.body_to_world.translation() = Eigen::Vector3d(kStartX + kSpeed * t, 0, kHeight);
    s.body_to_world.linear() =
        Eigen::AngleAxisd(kYawAmplitude * std::sin(2 * M_PI * t / kYawPeriod),
                          Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
    s.camera_to_world = s.body_to_world * body_to_camera;
    samples_.push_back(s);
  }
}

sim::DepthFrame ForestFlight::render(const FlightSample& sample, std::mt19937_64& rng) const {
  return renderer_.render_depth(world_, {}, sample.camera_to_world, rng);
}

sim::DepthFrame ForestFlight::render_exact(const FlightSample& sample) const {
  std::mt19937_64 rng(0);  // the exact camera's frames do not depend on it
  return exact_renderer_.render_depth(world_, {}, sample.camera_to_world, rng);
}

DepthImage ForestFlight::image_of(const sim::DepthFrame& frame, const FlightSample& sample) const {
  DepthImage image;
  image.width = frame.width;
  image.height = frame.height;
  image.fx = intrinsics_.fx;
  image.fy = intrinsics_.fy;
  image.cx = intrinsics_.cx;
  image.cy = intrinsics_.cy;
  image.min_range_m = camera_.min_range_m;
  image.max_range_m = camera_.max_range_m;
  image.camera_to_world = sample.camera_to_world;
  image.depth_m = frame.depth_m.data();
  return image;
}

depth_image_t ForestFlight::message_of(const sim::DepthFrame& frame,
                                       const FlightSample& sample) const {
  depth_image_t msg{};
  msg.utime = sample.utime;
  msg.intrinsics.width = frame.width;
  msg.intrinsics.height = frame.height;
  msg.intrinsics.fx = intrinsics_.fx;
  msg.intrinsics.fy = intrinsics_.fy;
  msg.intrinsics.cx = intrinsics_.cx;
  msg.intrinsics.cy = intrinsics_.cy;
  msg.camera_pose = to_pose(sample.camera_to_world);
  msg.min_range_m = float(camera_.min_range_m);
  msg.max_range_m = float(camera_.max_range_m);
  set_array(msg.depth_m, msg.num_pixels, frame.depth_m);
  return msg;
}

}  // namespace mpcde::depth_mapper
