#include "mpcde/scripted_pilot/straight_line.hpp"

#include <gtest/gtest.h>

using mpcde::scripted_pilot::StraightLine;

TEST(StraightLine, RespectsLimitsAndArrivesAtRest) {
  const Eigen::Vector3d start(0, 0, 1), goal(10, 0, 1);
  StraightLine line(start, goal, 1.0, 2.0, 0.0);
  EXPECT_NEAR(line.duration(), 10.5, 1e-9);  // 0.5 s ramps at both ends around 9.5 m of cruise
  double last_s = -1;
  for (double t = 0; t <= line.duration(); t += 0.01) {
    const auto sp = line.sample(t);
    EXPECT_LE(sp.velocity.norm(), 1.0 + 1e-9);
    EXPECT_LE(sp.acceleration.norm(), 2.0 + 1e-9);
    EXPECT_GE(sp.position.x(), last_s - 1e-12);
    last_s = sp.position.x();
  }
  const auto end = line.sample(line.duration() + 5);
  EXPECT_NEAR((end.position - goal).norm(), 0, 1e-9);
  EXPECT_NEAR(end.velocity.norm(), 0, 1e-12);
}

TEST(StraightLine, ShortLineUsesATriangleProfile) {
  StraightLine line({0, 0, 1}, {0, 0.5, 1}, 2.0, 2.0, 0.3);
  EXPECT_NEAR(line.duration(), 2 * std::sqrt(0.5 / 2.0), 1e-9);
  EXPECT_NEAR(line.sample(line.duration() / 2).position.y(), 0.25, 1e-9);
  EXPECT_NEAR(line.sample(0).yaw, M_PI / 2, 1e-12);
}

TEST(StraightLine, ZeroLengthHoldsStartYaw) {
  StraightLine line({1, 2, 1}, {1, 2, 1}, 1.0, 1.0, 0.7);
  EXPECT_EQ(line.duration(), 0.0);
  EXPECT_DOUBLE_EQ(line.sample(3).yaw, 0.7);
  EXPECT_TRUE(line.sample(3).position.isApprox(Eigen::Vector3d(1, 2, 1)));
}
