// 3-D positions of detected drones (paper Sec. IV-B): the depth at the box centre from the
// aligned depth image, back-projected with the intrinsics (Eq. 7) and moved into the world with
// the camera pose at capture (Eq. 8), with a covariance that grows with depth.
#pragma once

#include "mpcde/detector/box_detector.hpp"

#include <Eigen/Geometry>

#include <optional>
#include <vector>

namespace mpcde::detector {

// Pinhole intrinsics; pixel column i covers u in [i, i + 1).
struct PinholeIntrinsics {
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
};

// Row-major z-depth along the optical axis, in metres; 0 or NaN = no return.
struct DepthView {
  const float* depth_m = nullptr;
  int width = 0, height = 0;
};

// Standard deviations of the position: across the ray c + d k / f (the box centre misses the drone
// centre by a part of the drone, plus k pixels), along it a + b d^2 (the depth camera's noise).
struct LocalizerConfig {
  double body_half_depth_m = 0.04;    // the depth hits the drone's near side; its centre lies behind
  double lateral_sigma_m = 0.02;      // c, m
  double lateral_sigma_px = 1.0;      // k, pixels
  double depth_sigma_m = 0.04;        // a, m
  double depth_sigma_per_m2 = 0.004;  // b, 1/m
};

struct LocatedDrone {
  ImageBox box;
  float depth_m = 0;                  // median depth around the box centre
  Eigen::Vector3d position;           // m, drone centre in W
  Eigen::Matrix3d covariance;         // m^2, in W
};

// The median of the valid depths among the 3 x 3 depth pixels around the centre of BOX (given in
// an RGB image of RGB_WIDTH x RGB_HEIGHT with the same field of view), counting only pixels that
// overlap the box: a drone seen edge-on is a box one or two depth pixels tall, and the pixels
// above and below it see the background. With an even count the nearer middle value is taken,
// for the same reason. nullopt when no pixel there is valid.
std::optional<float> median_depth_at_centre(const DepthView& depth, const ImageBox& box, int rgb_width,
                                            int rgb_height);

// Eq. 7 and 8 at the box centre: nullopt when the depth there is all invalid (such detections are
// dropped: a box without a range is no neighbour position).
std::optional<LocatedDrone> locate(const ImageBox& box, const PinholeIntrinsics& rgb, const DepthView& depth,
                                   const Eigen::Isometry3d& camera_pose, const LocalizerConfig& config);

// locate() for each box, keeping those with a depth.
std::vector<LocatedDrone> locate_all(const std::vector<ImageBox>& boxes, const PinholeIntrinsics& rgb,
                                     const DepthView& depth, const Eigen::Isometry3d& camera_pose,
                                     const LocalizerConfig& config);

}  // namespace mpcde::detector
