#include "mpcde/depth_mapper/mapper.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

using namespace mpcde::depth_mapper;
namespace local_map = mpcde::local_map;

namespace {

// A 128 x 96 camera at (0, 0, 1.5) looking along +x, 90 x 73.7 deg.
struct Camera {
  static constexpr int kWidth = 128, kHeight = 96;
  std::vector<float> depth = std::vector<float>(kWidth * kHeight, 0.0f);

  float& at(int u, int v) { return depth[v * kWidth + u]; }
  DepthImage image() const {
    DepthImage image;
    image.width = kWidth;
    image.height = kHeight;
    image.fx = image.fy = 64;
    image.cx = 64;
    image.cy = 48;
    image.min_range_m = 0.3;
    image.max_range_m = 5.0;
    // Optical z along world x, optical x along world -y, optical y along world -z.
    image.camera_to_world.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    image.camera_to_world.translation() = Eigen::Vector3d(0, 0, 1.5);
    image.depth_m = depth.data();
    return image;
  }
};

local_map::CellState state_at(const Mapper& m, const Eigen::Vector3d& p) {
  return m.window().state(m.window().geometry().cell_of(p));
}

void integrate(Mapper& mapper, const Camera& camera, int frames) {
  for (int n = 0; n < frames; ++n) mapper.integrate(camera.image());
}

}  // namespace

TEST(Mapper, AWallAheadIsOccupiedWithFreeSpaceBeforeIt) {
  Camera camera;
  for (float& d : camera.depth) d = 2.0f;  // a wall at x = 2 facing the camera
  Mapper mapper{MapperSettings{}};
  integrate(mapper, camera, 3);
  EXPECT_EQ(state_at(mapper, {2.0, 0.0, 1.5}), local_map::CellState::kOccupied);
  EXPECT_EQ(state_at(mapper, {2.0, 1.5, 2.5}), local_map::CellState::kOccupied);  // off the optical axis
  EXPECT_EQ(state_at(mapper, {1.0, 0.3, 1.2}), local_map::CellState::kFree);
  EXPECT_EQ(state_at(mapper, {2.5, 0.0, 1.5}), local_map::CellState::kUnknown);   // behind the wall
  EXPECT_EQ(state_at(mapper, {1.0, 0.0, 3.0}), local_map::CellState::kUnknown);   // outside the view

  const local_map::LocalMap map = mapper.local_map(0.0);
  EXPECT_NEAR(map.obstacle_distance({1.5, 0.0, 1.5}).distance, 0.5, 1e-6);
  EXPECT_LE(map.free_distance({1.5, 0.0, 1.5}).distance, 0.5 + 1e-6);
}

TEST(Mapper, DropoutsDoNotClearButOpenSpaceDoes) {
  Camera camera;
  // The top half sees nothing within range, the bottom half a wall at 2 m with dropouts (0 and
  // NaN) sprinkled in.
  for (int v = Camera::kHeight / 2; v < Camera::kHeight; ++v) {
    for (int u = 0; u < Camera::kWidth; ++u) {
      camera.at(u, v) = (u + v) % 7 == 0 ? 0.0f : (u + v) % 11 == 0 ? NAN : 2.0f;
    }
  }
  Mapper mapper{MapperSettings{}};
  integrate(mapper, camera, 3);
  // Open space is cleared up to no_return_clear_m (4.5 m), and not beyond.
  EXPECT_EQ(state_at(mapper, {3.0, 0.0, 2.5}), local_map::CellState::kFree);
  EXPECT_EQ(state_at(mapper, {4.4, 0.0, 2.0}), local_map::CellState::kFree);
  EXPECT_EQ(state_at(mapper, {4.8, 0.0, 2.0}), local_map::CellState::kUnknown);
  // Dropouts in the wall leave neither holes nor free space behind it.
  EXPECT_EQ(state_at(mapper, {2.0, 0.0, 1.0}), local_map::CellState::kOccupied);
  EXPECT_EQ(state_at(mapper, {3.0, 0.0, 1.0}), local_map::CellState::kUnknown);
  for (double y = -1.5; y <= 1.5; y += 0.1) {
    EXPECT_NE(state_at(mapper, {2.0, y, 1.0}), local_map::CellState::kFree) << y;
  }
}

TEST(Mapper, ANearReturnKeepsItsNeighboursFromClearing) {
  Camera camera;  // nothing in range, except a surface nearer than the sensor's minimum range
  for (int v = 40; v < 56; ++v) {
    for (int u = 56; u < 72; ++u) camera.at(u, v) = 0.1f;
  }
  Mapper mapper{MapperSettings{}};
  integrate(mapper, camera, 3);
  EXPECT_EQ(state_at(mapper, {3.0, 0.0, 1.5}), local_map::CellState::kUnknown);  // straight ahead
  EXPECT_EQ(state_at(mapper, {3.0, 2.0, 1.5}), local_map::CellState::kFree);     // open space elsewhere
}

TEST(Mapper, ReturnsBeyondTheIntegrationRangeOnlyClear) {
  Camera camera;
  for (float& d : camera.depth) d = 4.8f;
  MapperSettings settings;
  settings.max_range_m = 3.0;
  Mapper mapper{settings};
  integrate(mapper, camera, 3);
  EXPECT_EQ(state_at(mapper, {2.9, 0.0, 1.5}), local_map::CellState::kFree);
  EXPECT_EQ(state_at(mapper, {3.5, 0.0, 1.5}), local_map::CellState::kUnknown);
  EXPECT_EQ(state_at(mapper, {4.8, 0.0, 1.5}), local_map::CellState::kUnknown);
}

TEST(Mapper, ReturnsBeyondTheWindowClearUpToItsEdge) {
  Camera camera;
  for (float& d : camera.depth) d = 3.5f;
  MapperSettings settings;
  settings.window.xy_m = 4.0;  // x, y in [-2.05, 1.95)
  Mapper mapper{settings};
  integrate(mapper, camera, 3);
  EXPECT_EQ(state_at(mapper, {1.9, 0.0, 1.5}), local_map::CellState::kFree);
  EXPECT_EQ(state_at(mapper, {1.9, 1.5, 2.5}), local_map::CellState::kFree);
  const std::vector<local_map::CellState> cells = mapper.window().states();
  EXPECT_EQ(std::count(cells.begin(), cells.end(), local_map::CellState::kOccupied), 0);
}
