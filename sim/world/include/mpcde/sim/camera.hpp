// Depth and RGB cameras rendered by ray casting one ray per pixel centre through the world and
// the other drones (an analytic quadrotor model). Pinhole, no distortion, no motion blur.
//
// Frames: the camera optical frame C has x right, y down, z forward; pixel (u, v) of a point is
// u = fx x/z + cx, v = fy y/z + cy, and pixel column i covers u in [i, i+1) (centre i + 0.5).
#pragma once

#include "mpcde/cpu_build/cpu_build.hpp"
#include "mpcde/sim/world.hpp"

#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <random>
#include <vector>

namespace mpcde::sim {

struct CameraSpec {
  double hfov_deg = 85, vfov_deg = 58;  // full angles, each in (0, 180)
  int width = 160, height = 120;        // depth resolution
  double min_range_m = 0.3, max_range_m = 5.0;  // z-depth limits of a return
  double depth_noise_per_m2 = 0.002;    // sigma = k * d^2
  double dropout_probability = 0.01;    // per pixel, independent
};

struct Intrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// fx = (width/2) / tan(hfov/2), fy = (height/2) / tan(vfov/2), cx = width/2, cy = height/2.
Intrinsics intrinsics_of(const CameraSpec& spec);
// The same fields of view at another resolution (the RGB camera).
Intrinsics intrinsics_of(const CameraSpec& spec, int width, int height);

// T_BC, the optical frame in the body frame (p_B = T_BC p_C): z_C = x_B, x_C = -y_B, y_C = -z_B,
// origin forward_offset_m along x_B. The camera pose in W is then T_WB * T_BC.
Eigen::Isometry3d body_to_camera_optical(double forward_offset_m = 0.05);

// A drone the camera may see; leave the camera's own drone out of the list.
struct DroneBody {
  int id = 0;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // body -> W
  double radius = 0.15;                                    // rotor-tip radius; the model scales with it
};

struct DepthFrame {
  std::vector<float> depth_m;  // row-major z-depth along the optical axis; 0 = no return
  int width = 0, height = 0;
};

// Per-run lighting and textures of the RGB camera; colours are RGB in [0, 1].
// The defaults are standard(): fixed, for tests and reproducible figures.
struct Appearance {
  Eigen::Vector3d light_direction{0.42, 0.28, 0.86};  // unit, from the scene towards the sun
  double ambient = 0.38, diffuse = 0.62;               // Lambert: ambient + diffuse * max(0, n.l)
  Eigen::Vector3d sky_top{0.30, 0.50, 0.85}, sky_horizon{0.75, 0.82, 0.90};
  Eigen::Vector3d floor_a{0.36, 0.42, 0.22}, floor_b{0.28, 0.34, 0.18};  // checker tiles
  Eigen::Vector3d obstacle_base{0.40, 0.29, 0.19};     // bark
  double floor_tile_m = 1.0;                           // checker square side
  double fog_distance_m = 30;                          // colour keeps exp(-d / fog) of itself
  double texture_contrast = 0.35;                      // amplitude of bark and floor noise
  uint64_t texture_seed = 1;                           // pattern of bark and floor noise

  // Sun azimuth and elevation (20-75 deg), light levels, sky from clear to overcast, ground
  // palette, bark tone, tile size, fog and texture all drawn from `seed` (portable).
  static Appearance random(uint64_t seed);
  static Appearance standard();
};

// Truth of one drone that is visible in an RGB frame, from the pixels whose ray sees it first.
struct DroneBox {
  int id = 0;
  double u_min = 0, v_min = 0, u_max = 0, v_max = 0;  // pixel edges: [u_min, u_max) x [v_min, v_max)
  int visible_pixels = 0;           // pixels where this drone is the nearest surface
  int total_pixels_unoccluded = 0;  // pixels whose ray meets it, occluders ignored
  double distance_m = 0;            // camera to drone centre
};

struct RgbFrame {
  std::vector<uint8_t> rgb;     // rgb8, row-major
  std::vector<DroneBox> drones;  // in the order of the drones given, only those visible
  int width = 0, height = 0;
};

// Stateless between calls: one renderer may serve every drone, from several threads at once.
struct PixelRays;  // camera.cpp

class CameraRenderer {
 public:
  // Throws std::invalid_argument on a malformed spec. `build`: the instruction set of the RGB
  // shading's noise (mpcde/cpu_build; every build gives the same image).
  explicit CameraRenderer(CameraSpec spec, cpu_build::Build build = cpu_build::chosen_build());

  // Per pixel: the nearest of world and drones; its z-depth d gets noise N(0, (k d^2)^2) and the
  // pixel drops out with dropout_probability; 0 unless both the true and the noisy depth lie in
  // [min_range_m, max_range_m]. The noise comes from `rng` (Box-Muller, portable).
  DepthFrame render_depth(const World& world, const std::vector<DroneBody>& drones,
                          const Eigen::Isometry3d& camera_pose /* optical -> W */,
                          std::mt19937_64& rng) const;
  // Sky gradient with the sun, checker floor, bark-textured obstacles and the drones, Lambert
  // lit, in distance fog; no shadows. The ceiling is painted as sky. Same fields of view as the
  // depth camera at width x height.
  RgbFrame render_rgb(const World& world, const std::vector<DroneBody>& drones,
                      const Eigen::Isometry3d& camera_pose, const Appearance& appearance,
                      int width, int height) const;

  const CameraSpec& spec() const;

 private:
  struct PixelRayCache;  // each resolution's pixels' rays in the camera's frame (camera.cpp)
  const PixelRays& pixel_rays(const Intrinsics& K) const;

  CameraSpec spec_;
  cpu_build::Build build_;
  std::shared_ptr<PixelRayCache> pixel_rays_;
};

}  // namespace mpcde::sim
