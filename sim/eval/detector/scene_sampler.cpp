#include "mpcde/eval/scene_sampler.hpp"

#include "mpcde/sim/forest.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace mpcde::detector {
namespace {

const sim::Bounds kBounds{{-10, -10, 0}, {10, 10, 4}};
constexpr double kMaxTilt = 0.3;        // rad, roll and pitch of the camera's drone
constexpr double kMaxOtherTilt = 0.4;   // rad, roll and pitch of the drones it sees
constexpr double kOffImage = 0.1;       // drone centres may lie this fraction of a side outside
constexpr double kDroneGap = 0.4;       // m between drone centres
constexpr int kAttemptsPerDrone = 100;

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

// Portable draws (std::mt19937_64 is specified bit for bit, its distributions are not), one per
// statement so that the order of evaluation is fixed.
class Draw {
 public:
  explicit Draw(uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * double(rng_() >> 11) * 0x1.0p-53; }
  int below(int n) { return int(rng_() % uint64_t(n)); }
  uint64_t bits() { return rng_(); }

 private:
  std::mt19937_64 rng_;
};

Eigen::Matrix3d attitude(Draw& draw, double max_tilt) {
  const double yaw = draw.uniform(-M_PI, M_PI);
  const double pitch = draw.uniform(-max_tilt, max_tilt);
  const double roll = draw.uniform(-max_tilt, max_tilt);
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// Up to two walls or boxes, none within reach of the camera.
std::vector<sim::Prism> walls(Draw& draw, const Eigen::Vector2d& camera_xy) {
  std::vector<sim::Prism> prisms;
  const int count = draw.below(3);
  for (int k = 0; k < count; ++k) {
    const double x = draw.uniform(-9, 9);
    const double y = draw.uniform(-9, 9);
    const double length = draw.uniform(1, 5);
    const double width = draw.uniform(0.15, 1.0);
    const double yaw = draw.uniform(-M_PI, M_PI);
    const double height = draw.uniform(1.5, kBounds.max.z());
    const Eigen::Vector2d centre(x, y);
    if ((centre - camera_xy).norm() < 0.5 * std::hypot(length, width) + 0.6) continue;
    prisms.push_back(sim::make_box(centre, {length, width}, yaw, 0, height));
  }
  return prisms;
}

std::vector<sim::Prism> obstacles(Draw& draw, const Eigen::Vector2d& camera_xy) {
  std::vector<sim::Prism> prisms = walls(draw, camera_xy);
  sim::ForestSpec forest;
  forest.density_per_m2 = draw.uniform(0, 0.2);
  forest.radius_min = draw.uniform(0.1, 0.25);
  forest.radius_max = forest.radius_min + draw.uniform(0, 0.3);
  forest.min_gap = draw.uniform(0.6, 1.6);
  forest.region_min = {-9.5, -9.5};
  forest.region_max = {9.5, 9.5};
  forest.keep_out = {{camera_xy, 0.6}};
  forest.z_max = kBounds.max.z();
  const uint64_t forest_seed = draw.bits();
  for (sim::Prism& p : sim::generate_forest(forest, forest_seed, prisms)) prisms.push_back(std::move(p));
  return prisms;
}

Eigen::Isometry3d camera_pose(Draw& draw) {
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  const double x = draw.uniform(-8, 8);
  const double y = draw.uniform(-8, 8);
  const double z = draw.uniform(0.6, 3.2);
  body.translation() = Eigen::Vector3d(x, y, z);
  body.linear() = attitude(draw, kMaxTilt);
  return body * sim::body_to_camera_optical();
}

bool free_for_drone(const Scene& scene, const Eigen::Vector3d& p, double radius) {
  const double margin = radius + 0.05;
  if ((p.array() < kBounds.min.array() + margin).any() || (p.array() > kBounds.max.array() - margin).any()) {
    return false;
  }
  if (scene.world.obstacle_distance(p) < margin) return false;
  for (const sim::DroneBody& other : scene.drones) {
    if ((other.pose.translation() - p).norm() < kDroneGap) return false;
  }
  return true;
}

// Drones whose centres lie in (or just outside) the RGB image, at uniform distances.
void place_drones(const SceneSpec& spec, Draw& draw, Scene& scene) {
  const sim::Intrinsics K = sim::intrinsics_of(spec.camera, spec.rgb_width, spec.rgb_height);
  const int count = 1 + draw.below(spec.max_drones);
  for (int k = 0; k < count; ++k) {
    for (int attempt = 0; attempt < kAttemptsPerDrone; ++attempt) {
      const double u = draw.uniform(-kOffImage * K.width, (1 + kOffImage) * K.width);
      const double v = draw.uniform(-kOffImage * K.height, (1 + kOffImage) * K.height);
      const double distance = draw.uniform(spec.min_distance_m, spec.max_distance_m);
      const Eigen::Vector3d ray = Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1).normalized();
      sim::DroneBody drone;
      drone.id = 8 * k + 1 + draw.below(8);  // unique; the id picks the front rotors' colour
      drone.pose.linear() = attitude(draw, kMaxOtherTilt);
      drone.pose.translation() = scene.camera_pose * (distance * ray);
      if (!free_for_drone(scene, drone.pose.translation(), drone.radius)) continue;
      scene.drones.push_back(drone);
      break;
    }
  }
}

}  // namespace

Scene sample_scene(const SceneSpec& spec, uint64_t seed, int index) {
  if (spec.max_drones < 1 || !(spec.min_distance_m > 0) || spec.max_distance_m < spec.min_distance_m) {
    throw std::invalid_argument("SceneSpec: need max_drones >= 1 and 0 < min_distance_m <= max_distance_m");
  }
  Draw draw(splitmix64(splitmix64(seed) ^ uint64_t(index)));
  const Eigen::Isometry3d pose = camera_pose(draw);
  std::vector<sim::Prism> prisms = obstacles(draw, pose.translation().head<2>());
  const uint64_t appearance_seed = draw.bits();
  Scene scene{sim::World(kBounds, std::move(prisms)), pose, {}, sim::Appearance::random(appearance_seed)};
  place_drones(spec, draw, scene);
  return scene;
}

sim::RgbFrame render_rgb(const SceneSpec& spec, const Scene& scene) {
  return sim::CameraRenderer(spec.camera)
      .render_rgb(scene.world, scene.drones, scene.camera_pose, scene.appearance, spec.rgb_width,
                  spec.rgb_height);
}

sim::DepthFrame render_depth(const SceneSpec& spec, const Scene& scene, uint64_t noise_seed) {
  std::mt19937_64 rng(noise_seed);
  return sim::CameraRenderer(spec.camera).render_depth(scene.world, scene.drones, scene.camera_pose, rng);
}

bool mostly_hidden(const sim::DroneBox& box) { return 2 * box.visible_pixels < box.total_pixels_unoccluded; }

const sim::DroneBody& body_of(const Scene& scene, const sim::DroneBox& box) {
  for (const sim::DroneBody& body : scene.drones) {
    if (body.id == box.id) return body;
  }
  throw std::logic_error("body_of: no drone with the box's id");
}

}  // namespace mpcde::detector
