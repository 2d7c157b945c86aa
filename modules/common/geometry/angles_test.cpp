#include "mpcde/geometry/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>

using mpcde::geometry::wrap_angle;

TEST(WrapAngle, LandsInMinusPiToPiWithPiItself) {
  EXPECT_EQ(wrap_angle(0), 0);
  EXPECT_NEAR(wrap_angle(3.0), 3.0, 1e-12);
  EXPECT_NEAR(wrap_angle(-6.0), 2 * M_PI - 6.0, 1e-12);
  EXPECT_NEAR(wrap_angle(6.0), 6.0 - 2 * M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(wrap_angle(7 * M_PI), M_PI, 1e-9);
  EXPECT_NEAR(wrap_angle(-100.0), -100.0 + 32 * M_PI, 1e-9);
}

TEST(WrapAngle, EveryResultIsInRangeAndTheSameAngle) {
  for (double a = -50; a <= 50; a += 0.01) {
    const double w = wrap_angle(a);
    ASSERT_GT(w, -M_PI) << a;
    ASSERT_LE(w, M_PI) << a;
    ASSERT_NEAR(std::remainder(w - a, 2 * M_PI), 0.0, 1e-9) << a;
  }
}
