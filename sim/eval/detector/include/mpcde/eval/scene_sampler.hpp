// Random labelled scenes from the simulator's cameras. The detector's training set, its held-out
// evaluation and its tests all draw from here, so they see the same kind of images the simulator
// publishes: forests and walls, 1-4 other drones at random poses, random lighting and textures.
#pragma once

#include "mpcde/sim/camera.hpp"
#include "mpcde/sim/world.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <vector>

namespace mpcde::detector {

struct SceneSpec {
  sim::CameraSpec camera;                  // the simulator's default camera (depth resolution)
  int rgb_width = 320, rgb_height = 240;   // the simulator's default RGB resolution
  double min_distance_m = 0.5, max_distance_m = 6.0;  // camera to the centre of a drone
  int max_drones = 4;                      // each scene has 1 to max_drones others
};

struct Scene {
  sim::World world;
  Eigen::Isometry3d camera_pose;           // optical frame -> W
  std::vector<sim::DroneBody> drones;      // the others (truth), ids unique
  sim::Appearance appearance;
};

// Scene INDEX of the stream SEED: the same on every machine, and streams of different seeds share
// no scene (each scene's own seed is a hash of both).
Scene sample_scene(const SceneSpec& spec, uint64_t seed, int index);

sim::RgbFrame render_rgb(const SceneSpec& spec, const Scene& scene);
// Depth noise and dropouts are drawn from NOISE_SEED.
sim::DepthFrame render_depth(const SceneSpec& spec, const Scene& scene, uint64_t noise_seed);

// Fewer than half of the pixels whose rays meet the drone see it first: the label of a drone
// hidden behind a pillar. Such boxes are neither taught nor counted (see README).
bool mostly_hidden(const sim::DroneBox& box);

// The drone of BOX among DRONES (by id).
const sim::DroneBody& body_of(const Scene& scene, const sim::DroneBox& box);

}  // namespace mpcde::detector
