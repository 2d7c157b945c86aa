#include "mpcde/yaw_planner/visibility.hpp"

#include "mpcde/yaw_planner/yaw_math.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mpcde::yaw_planner;

namespace {

const Eigen::Vector3d kOrigin(0, 0, 1.2);

Eigen::Vector3d at_bearing(double bearing, double distance, double dz = 0) {
  return kOrigin + Eigen::Vector3d(distance * std::cos(bearing), distance * std::sin(bearing), dz);
}

constexpr double kDeg = M_PI / 180;

}  // namespace

TEST(Visibility, FieldOfViewRangeAndElevation) {
  const CameraModel camera;
  EXPECT_TRUE(in_view(camera, sight(camera, kOrigin, at_bearing(40 * kDeg, 3)), 0));
  EXPECT_FALSE(in_view(camera, sight(camera, kOrigin, at_bearing(45 * kDeg, 3)), 0));
  EXPECT_TRUE(in_view(camera, sight(camera, kOrigin, at_bearing(45 * kDeg, 3)), 10 * kDeg));
  EXPECT_FALSE(in_view(camera, sight(camera, kOrigin, at_bearing(0, 5.5)), 0));
  EXPECT_FALSE(in_view(camera, sight(camera, kOrigin, at_bearing(0, 1, 1)), 0));  // 45 deg up
  // Across +-pi.
  EXPECT_TRUE(in_view(camera, sight(camera, kOrigin, at_bearing(-170 * kDeg, 2)), 170 * kDeg));
}

TEST(Visibility, ShareWeighsNearTargetsMore) {
  const CameraModel camera;
  const std::vector<Sighting> targets{sight(camera, kOrigin, at_bearing(0, 1)),
                                      sight(camera, kOrigin, at_bearing(M_PI, 4))};
  const double near = visibility_share(camera, targets, 0, 0.1);
  const double far = visibility_share(camera, targets, M_PI, 0.1);
  EXPECT_NEAR(near + far, 1, 1e-12);
  EXPECT_NEAR(near / far, (4 + 0.1) / (1 + 0.1), 1e-9);
  EXPECT_EQ(visibility_share(camera, {}, 0, 0.1), 0);
}

TEST(Visibility, ObservingYawIsACircularMeanAcrossPlusMinusPi) {
  const CameraModel camera;
  // Eq. 6 as printed averages +179 and -179 deg to 0: straight away from both.
  const auto behind = observing_yaw({sight(camera, kOrigin, at_bearing(179 * kDeg, 2)),
                                     sight(camera, kOrigin, at_bearing(-179 * kDeg, 2))},
                                    0.1);
  ASSERT_TRUE(behind.has_value());
  EXPECT_NEAR(std::abs(*behind), M_PI, 1e-9);
  EXPECT_GT(*behind, 0);  // (-pi, pi]
  // Unequal distances pull towards the nearer: 1 m at +170 deg, 3 m at -170 deg.
  const auto pulled = observing_yaw({sight(camera, kOrigin, at_bearing(170 * kDeg, 1)),
                                     sight(camera, kOrigin, at_bearing(-170 * kDeg, 3))},
                                    0.1);
  ASSERT_TRUE(pulled.has_value());
  EXPECT_GT(*pulled, 170 * kDeg);
  EXPECT_LT(*pulled, M_PI);
  // Opposite and equal: no direction.
  EXPECT_FALSE(observing_yaw({sight(camera, kOrigin, at_bearing(0, 2)),
                              sight(camera, kOrigin, at_bearing(M_PI, 2))},
                             0.1)
                   .has_value());
  EXPECT_FALSE(observing_yaw({}, 0.1).has_value());
}
