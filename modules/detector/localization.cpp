#include "mpcde/detector/localization.hpp"

#include <algorithm>
#include <cmath>

namespace mpcde::detector {

std::optional<float> median_depth_at_centre(const DepthView& depth, const ImageBox& box, int rgb_width,
                                            int rgb_height) {
  const double sx = double(depth.width) / rgb_width, sy = double(depth.height) / rgb_height;
  const int ci = int(std::floor(box.centre_u() * sx)), cj = int(std::floor(box.centre_v() * sy));
  // Depth pixels [i, i + 1) overlapping the box's span, within one of the centre pixel.
  const int i0 = std::max({ci - 1, int(std::floor(box.u_min * sx)), 0});
  const int i1 = std::min({ci + 1, int(std::ceil(box.u_max * sx)) - 1, depth.width - 1});
  const int j0 = std::max({cj - 1, int(std::floor(box.v_min * sy)), 0});
  const int j1 = std::min({cj + 1, int(std::ceil(box.v_max * sy)) - 1, depth.height - 1});
  std::vector<float> valid;
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      const float d = depth.depth_m[std::size_t(j) * depth.width + i];
      if (std::isfinite(d) && d > 0) valid.push_back(d);
    }
  }
  if (valid.empty()) return std::nullopt;
  const auto middle = valid.begin() + (valid.size() - 1) / 2;
  std::nth_element(valid.begin(), middle, valid.end());
  return *middle;
}

std::optional<LocatedDrone> locate(const ImageBox& box, const PinholeIntrinsics& rgb, const DepthView& depth,
                                   const Eigen::Isometry3d& camera_pose, const LocalizerConfig& config) {
  const std::optional<float> d = median_depth_at_centre(depth, box, rgb.width, rgb.height);
  if (!d) return std::nullopt;
  // Eq. 7: p_c = d K^-1 [u, v, 1]^T, then on along the ray to the drone's centre.
  const Eigen::Vector3d pixel_ray((box.centre_u() - rgb.cx) / rgb.fx, (box.centre_v() - rgb.cy) / rgb.fy, 1);
  const Eigen::Vector3d ray = pixel_ray.normalized();
  const Eigen::Vector3d p_c = *d * pixel_ray + config.body_half_depth_m * ray;
  // Lateral error from the box centre, range error from the depth camera, about the ray.
  const double sigma_lateral = config.lateral_sigma_m + config.lateral_sigma_px * *d / (0.5 * (rgb.fx + rgb.fy));
  const double sigma_range = config.depth_sigma_m + config.depth_sigma_per_m2 * *d * *d;
  const Eigen::Matrix3d along = ray * ray.transpose();
  const Eigen::Matrix3d covariance_c = sigma_lateral * sigma_lateral * (Eigen::Matrix3d::Identity() - along) +
                                       sigma_range * sigma_range * along;
  // Eq. 8: the image's pose already holds the body pose and the camera extrinsic.
  const Eigen::Matrix3d R = camera_pose.linear();
  return LocatedDrone{box, *d, camera_pose * p_c, R * covariance_c * R.transpose()};
}

std::vector<LocatedDrone> locate_all(const std::vector<ImageBox>& boxes, const PinholeIntrinsics& rgb,
                                     const DepthView& depth, const Eigen::Isometry3d& camera_pose,
                                     const LocalizerConfig& config) {
  std::vector<LocatedDrone> located;
  for (const ImageBox& box : boxes) {
    if (auto drone = locate(box, rgb, depth, camera_pose, config)) located.push_back(*drone);
  }
  return located;
}

}  // namespace mpcde::detector
