#include "mpcde/sim/offboard_link.hpp"

#include <gtest/gtest.h>

using namespace mpcde::sim;

TEST(OffboardLink, FliesTheStreamAndHoldsWhereItIsOnceTheStreamIsLost) {
  Setpoint start;
  start.position = {0, 0, 1.2};
  OffboardLink link(start, 1000000);
  EXPECT_EQ(link.command(500000, {0, 0, 1.2}, 0).position, start.position);
  Setpoint moving;
  moving.position = {1, 0, 1.2};
  moving.velocity = {1, 0, 0};
  link.receive(moving, 600000);
  // Up to the loss time after its stamp, the last setpoint is flown as it was sent.
  EXPECT_EQ(link.command(1600000, {1.5, 0, 1.2}, 0.1).velocity, moving.velocity);
  EXPECT_FALSE(link.holding());
  // Then the vehicle holds at rest where it was, with its yaw, and keeps that hold.
  const Setpoint& hold = link.command(1600001, {1.6, 0.1, 1.2}, 0.2);
  EXPECT_TRUE(link.holding());
  EXPECT_EQ(hold.position, Eigen::Vector3d(1.6, 0.1, 1.2));
  EXPECT_TRUE(hold.velocity.isZero());
  EXPECT_TRUE(hold.acceleration.isZero());
  EXPECT_DOUBLE_EQ(hold.yaw, 0.2);
  EXPECT_EQ(link.command(5000000, {1.7, 0.1, 1.2}, 0.3).position, Eigen::Vector3d(1.6, 0.1, 1.2));
  // A setpoint again: flown at once.
  link.receive(moving, 5000000);
  EXPECT_FALSE(link.holding());
  EXPECT_EQ(link.command(5000000, {1.7, 0.1, 1.2}, 0.3).position, moving.position);
}
