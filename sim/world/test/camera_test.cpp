#include "mpcde/sim/camera.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace mpcde::sim {
namespace {

using Eigen::Vector3d;

const Bounds kBounds{{-20, -20, 0}, {20, 20, 3}};

// A level camera at p looking along yaw (the body frame's x axis).
Eigen::Isometry3d camera_at(const Vector3d& p, double yaw = 0) {
  Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
  body.linear() = Eigen::AngleAxisd(yaw, Vector3d::UnitZ()).toRotationMatrix();
  body.translation() = p;
  return body * body_to_camera_optical(0);
}

DroneBody drone_at(int id, const Vector3d& p, const Eigen::Matrix3d& attitude = Eigen::Matrix3d::Identity()) {
  DroneBody d;
  d.id = id;
  d.pose.linear() = attitude;
  d.pose.translation() = p;
  return d;
}

CameraSpec noiseless() {
  CameraSpec spec;
  spec.depth_noise_per_m2 = 0;
  spec.dropout_probability = 0;
  return spec;
}

TEST(Camera, IntrinsicsAndMounting) {
  CameraSpec spec;
  spec.hfov_deg = 90;
  spec.vfov_deg = 60;
  const Intrinsics K = intrinsics_of(spec);
  EXPECT_EQ(K.width, 160);
  EXPECT_NEAR(K.fx, 80, 1e-12);
  EXPECT_NEAR(K.fy, 60 / std::tan(M_PI / 6), 1e-12);
  EXPECT_EQ(K.cx, 80);
  EXPECT_EQ(K.cy, 60);
  EXPECT_NEAR(intrinsics_of(spec, 320, 240).fx, 160, 1e-12);

  const Eigen::Isometry3d T = body_to_camera_optical(0.05);
  EXPECT_TRUE(T.linear().col(2).isApprox(Vector3d::UnitX()));   // z_C = x_B
  EXPECT_TRUE(T.linear().col(0).isApprox(-Vector3d::UnitY()));  // x_C = -y_B
  EXPECT_TRUE(T.linear().col(1).isApprox(-Vector3d::UnitZ()));  // y_C = -z_B
  EXPECT_TRUE(T.translation().isApprox(Vector3d(0.05, 0, 0)));
  EXPECT_THROW(CameraRenderer(CameraSpec{0, 58}), std::invalid_argument);
}

// A pillar of radius 0.3 whose axis is 3 m straight ahead: the columns whose rays pass within
// 0.3 m of the axis see it, at z-depth equal to the x of the hit (the optical axis is x_W).
TEST(Camera, PillarAheadCoversTheRightColumnsAtTheRightDepth) {
  const double r = 0.3, D = 3.0;
  const World world(kBounds, {make_cylinder({D, 0}, r, 0, 3)});
  const CameraRenderer camera(noiseless());
  std::mt19937_64 rng(1);
  const DepthFrame f = camera.render_depth(world, {}, camera_at({0, 0, 1.5}), rng);
  const Intrinsics K = intrinsics_of(camera.spec());
  ASSERT_EQ(f.depth_m.size(), std::size_t(K.width * K.height));
  const int row = K.height / 2;
  int covered = 0;
  for (int i = 0; i < K.width; ++i) {
    const double a = (i + 0.5 - K.cx) / K.fx;  // the ray goes along (1, -a) horizontally
    const double reach = D * std::abs(a) / std::sqrt(1 + a * a);
    const float depth = f.depth_m[row * K.width + i];
    if (reach < r) {
      ++covered;
      const double q = 1 + a * a;
      const double x = (2 * D - std::sqrt(4 * D * D - 4 * q * (D * D - r * r))) / (2 * q);
      EXPECT_NEAR(depth, x, 1e-5) << "column " << i;
    } else {
      EXPECT_EQ(depth, 0.0f) << "column " << i;  // the floor at this row is beyond 5 m
    }
  }
  // Angular half-width asin(0.1) = 5.74 deg: |i + 0.5 - cx| < fx tan(5.74 deg) = 8.77 px.
  EXPECT_EQ(covered, 18);
  EXPECT_NEAR(f.depth_m[row * K.width + 79], D - r, 2e-3);
  EXPECT_NEAR(f.depth_m[row * K.width + 80], D - r, 2e-3);
  // A vertical face: the whole centre column reads the same z-depth.
  for (int j = 10; j < K.height - 10; ++j) EXPECT_NEAR(f.depth_m[j * K.width + 80], f.depth_m[row * K.width + 80], 1e-5);
}

TEST(Camera, DepthOutsideRangeIsZero) {
  const CameraRenderer camera(noiseless());
  const Intrinsics K = intrinsics_of(camera.spec());
  const int centre = (K.height / 2) * K.width + K.width / 2;
  std::mt19937_64 rng(1);
  const World far(kBounds, {make_box({7, 0}, {1, 4}, 0, 0, 3)});
  EXPECT_EQ(camera.render_depth(far, {}, camera_at({0, 0, 1.5}), rng).depth_m[centre], 0.0f);
  const World near(kBounds, {make_box({0.7, 0}, {1, 4}, 0, 0, 3)});  // face 0.2 m ahead
  EXPECT_EQ(camera.render_depth(near, {}, camera_at({0, 0, 1.5}), rng).depth_m[centre], 0.0f);
  const World in_range(kBounds, {make_box({5.0, 0}, {1, 4}, 0, 0, 3)});  // face 4.5 m ahead
  EXPECT_NEAR(camera.render_depth(in_range, {}, camera_at({0, 0, 1.5}), rng).depth_m[centre], 4.5, 1e-5);
}

TEST(Camera, DepthNoiseAndDropout) {
  CameraSpec spec;
  spec.depth_noise_per_m2 = 0.01;  // sigma 0.09 m at 3 m
  spec.dropout_probability = 0.1;
  const CameraRenderer camera(spec);
  const Bounds tall{{-20, -20, -20}, {20, 20, 20}};  // no floor or ceiling in view
  const World wall(tall, {make_box({3.5, 0}, {1, 20}, 0, -20, 20)});
  std::mt19937_64 rng(42);
  const DepthFrame f = camera.render_depth(wall, {}, camera_at({0, 0, 1.5}), rng);
  int zeros = 0, n = 0;
  double sum = 0, sum2 = 0;
  for (float z : f.depth_m) {
    if (z == 0) {
      ++zeros;
      continue;
    }
    ++n, sum += z - 3.0, sum2 += (z - 3.0) * (z - 3.0);
  }
  const double mean = sum / n, sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0, 0.005);
  EXPECT_NEAR(sigma, 0.09, 0.009);
  EXPECT_NEAR(double(zeros) / f.depth_m.size(), 0.1, 0.01);
  std::mt19937_64 again(42);
  EXPECT_EQ(camera.render_depth(wall, {}, camera_at({0, 0, 1.5}), again).depth_m, f.depth_m);
}

TEST(Camera, DroneAheadHasTruthBoxAtItsProjection) {
  const World world(kBounds, {});
  const CameraRenderer camera(noiseless());
  const Intrinsics K = intrinsics_of(camera.spec(), 320, 240);
  const Vector3d p(2, 0.5, 1.8);
  const RgbFrame f = camera.render_rgb(world, {drone_at(4, p)}, camera_at({0, 0, 1.5}), Appearance::standard(), 320, 240);
  ASSERT_EQ(f.drones.size(), 1u);
  const DroneBox& b = f.drones[0];
  EXPECT_EQ(b.id, 4);
  EXPECT_NEAR(b.distance_m, (p - Vector3d(0, 0, 1.5)).norm(), 1e-12);
  EXPECT_EQ(b.visible_pixels, b.total_pixels_unoccluded);
  // The centre projects to (cx - fx y/x, cy - fy dz/x); seen from below-front the box is the
  // rotor span (0.3 m -> fx 0.3/2 px wide) and a few pixels tall.
  const double u = K.cx - K.fx * p.y() / p.x(), v = K.cy - K.fy * (p.z() - 1.5) / p.x();
  EXPECT_NEAR(0.5 * (b.u_min + b.u_max), u, 2.0);
  EXPECT_NEAR(0.5 * (b.v_min + b.v_max), v, 3.0);
  EXPECT_NEAR(b.u_max - b.u_min, K.fx * 0.3 / p.x(), 3.0);
  EXPECT_LT(b.v_max - b.v_min, 12);
  EXPECT_GT(b.visible_pixels, 40);
  // The pixels inside the box differ from the empty scene's.
  const RgbFrame empty = camera.render_rgb(world, {}, camera_at({0, 0, 1.5}), Appearance::standard(), 320, 240);
  EXPECT_TRUE(empty.drones.empty());
  const std::size_t centre = (std::size_t(v) * 320 + std::size_t(u)) * 3;
  EXPECT_LT(f.rgb[centre] + f.rgb[centre + 1] + f.rgb[centre + 2], empty.rgb[centre] + empty.rgb[centre + 1] + empty.rgb[centre + 2]);
  std::size_t differing = 0;
  for (std::size_t k = 0; k < f.rgb.size(); k += 3) differing += f.rgb[k] != empty.rgb[k] || f.rgb[k + 1] != empty.rgb[k + 1];
  EXPECT_NEAR(double(differing), b.visible_pixels, 0.1 * b.visible_pixels);
}

TEST(Camera, DroneLookDependsOnAttitude) {
  const World world(kBounds, {});
  const CameraRenderer camera(noiseless());
  const Eigen::Isometry3d eye = camera_at({0, 0, 1.5});
  const Eigen::Matrix3d rolled = Eigen::AngleAxisd(M_PI / 2, Vector3d::UnitX()).toRotationMatrix();
  const auto level = camera.render_rgb(world, {drone_at(1, {2, 0, 1.5})}, eye, Appearance::standard(), 320, 240);
  const auto side = camera.render_rgb(world, {drone_at(1, {2, 0, 1.5}, rolled)}, eye, Appearance::standard(), 320, 240);
  ASSERT_EQ(level.drones.size(), 1u);
  ASSERT_EQ(side.drones.size(), 1u);
  const DroneBox &a = level.drones[0], &b = side.drones[0];
  EXPECT_GT(a.u_max - a.u_min, 3 * (a.v_max - a.v_min));  // edge-on: wide and flat
  EXPECT_GT(b.v_max - b.v_min, 3 * (b.u_max - b.u_min));  // on its side: tall and narrow
  EXPECT_GT(b.visible_pixels, 0);
}

TEST(Camera, DroneBehindPillarIsHidden) {
  const World world(kBounds, {make_cylinder({2, 0}, 0.3, 0, 3)});
  const CameraRenderer camera(noiseless());
  const Eigen::Isometry3d eye = camera_at({0, 0, 1.5});
  const RgbFrame hidden = camera.render_rgb(world, {drone_at(1, {4, 0, 1.5})}, eye, Appearance::standard(), 320, 240);
  const RgbFrame alone = camera.render_rgb(world, {}, eye, Appearance::standard(), 320, 240);
  EXPECT_TRUE(hidden.drones.empty());
  EXPECT_EQ(hidden.rgb, alone.rgb);
  std::mt19937_64 rng(1);
  const DepthFrame depth = camera.render_depth(world, {drone_at(1, {4, 0, 1.5})}, eye, rng);
  const DepthFrame depth_alone = camera.render_depth(world, {}, eye, rng);
  EXPECT_EQ(depth.depth_m, depth_alone.depth_m);

  // Half behind the pillar's edge (at 8.6 deg, the drone at 8.5 deg): partly visible.
  const RgbFrame half = camera.render_rgb(world, {drone_at(2, {4, 0.6, 1.5})}, eye, Appearance::standard(), 320, 240);
  ASSERT_EQ(half.drones.size(), 1u);
  EXPECT_GT(half.drones[0].visible_pixels, 0);
  EXPECT_LT(half.drones[0].visible_pixels, half.drones[0].total_pixels_unoccluded);
}

TEST(Camera, NearerDroneHidesFartherAndDepthSeesDrones) {
  const World world(kBounds, {});
  const CameraRenderer camera(noiseless());
  const Eigen::Isometry3d eye = camera_at({0, 0, 1.5});
  // Edge-on, the far drone shows through the gaps between the near one's arms and rotors.
  const RgbFrame f = camera.render_rgb(world, {drone_at(1, {4, 0, 1.5}), drone_at(2, {1.5, 0, 1.5})}, eye,
                                       Appearance::standard(), 320, 240);
  ASSERT_EQ(f.drones.size(), 2u);
  EXPECT_LT(f.drones[0].visible_pixels, f.drones[0].total_pixels_unoccluded / 2);
  EXPECT_EQ(f.drones[1].visible_pixels, f.drones[1].total_pixels_unoccluded);
  std::mt19937_64 rng(1);
  const DepthFrame d = camera.render_depth(world, {drone_at(1, {2, 0, 1.5})}, eye, rng);
  const Intrinsics K = intrinsics_of(camera.spec());
  // The body box's back face is 5 cm behind the centre, so 1.95 m ahead.
  EXPECT_NEAR(d.depth_m[(K.height / 2) * K.width + K.width / 2], 1.95, 1e-5);
}

TEST(Camera, AppearanceRandomIsSeeded) {
  const Appearance a = Appearance::random(5), b = Appearance::random(5), c = Appearance::random(6);
  EXPECT_EQ(a.light_direction, b.light_direction);
  EXPECT_EQ(a.floor_a, b.floor_a);
  EXPECT_EQ(a.texture_seed, b.texture_seed);
  EXPECT_NE(a.light_direction, c.light_direction);
  EXPECT_NEAR(a.light_direction.norm(), 1, 1e-12);
  EXPECT_GT(a.light_direction.z(), std::sin(20 * M_PI / 180) - 1e-12);
  const World world(kBounds, {make_cylinder({3, 0}, 0.3, 0, 3)});
  const CameraRenderer camera(noiseless());
  const auto one = camera.render_rgb(world, {}, camera_at({0, 0, 1.5}), a, 64, 48);
  const auto two = camera.render_rgb(world, {}, camera_at({0, 0, 1.5}), c, 64, 48);
  EXPECT_EQ(one.rgb.size(), 64u * 48u * 3u);
  EXPECT_NE(one.rgb, two.rgb);
}

// Every surface the shading textures (floor, trunk sides and tops, a box's flat sides), the sky
// and drones: each instruction-set build of the shading's noise paints the same bytes.
TEST(Camera, EveryBuildPaintsTheSameImage) {
  const World world(kBounds, {make_cylinder({3, 0.5}, 0.3, 0, 1.2), make_cylinder({5, -1.5}, 0.5, 0, 3),
                              make_box({6, 2}, {1.0, 0.6}, 0.4, 0, 2.5)});
  const std::vector<DroneBody> drones = {drone_at(1, {2, -0.4, 1.5}), drone_at(2, {4, 1.2, 1.8})};
  const Eigen::Isometry3d eye = camera_at({0, 0, 1.9}, 0.1);
  const Appearance appearance = Appearance::random(3);
  const RgbFrame baseline =
      CameraRenderer(noiseless(), cpu_build::Build::kBaseline).render_rgb(world, drones, eye, appearance, 320, 240);
  for (cpu_build::Build build : cpu_build::builds_here()) {
    const RgbFrame frame = CameraRenderer(noiseless(), build).render_rgb(world, drones, eye, appearance, 320, 240);
    EXPECT_EQ(frame.rgb, baseline.rgb) << cpu_build::build_name(build);
  }
}

}  // namespace
}  // namespace mpcde::sim
