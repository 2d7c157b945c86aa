#include "mpcde/logs/truth_timeline.hpp"

#include <gtest/gtest.h>

#include <cmath>

using mpcde::logs::DroneTruth;
using mpcde::logs::TruthTimeline;

namespace {

// A drone on the cubic p(t) = (t^3 - t, 2 t^2, 1) yawing at 0.5 rad/s, sampled exactly.
Eigen::Vector3d position(double t) { return {t * t * t - t, 2 * t * t, 1}; }
Eigen::Vector3d velocity(double t) { return {3 * t * t - 1, 4 * t, 0}; }

mpcde::drone_truth_t truth_of(int id, double t) {
  mpcde::drone_truth_t d{};
  d.id = id;
  const Eigen::Vector3d p = position(t), v = velocity(t);
  for (int a = 0; a < 3; ++a) {
    d.pose.position[a] = p[a];
    d.velocity[a] = v[a];
  }
  d.pose.orientation[0] = std::cos(0.25 * t);  // w, x, y, z: yaw 0.5 t
  d.pose.orientation[3] = std::sin(0.25 * t);
  return d;
}

mpcde::world_truth_t frame(double t, std::vector<int> ids) {
  mpcde::world_truth_t msg{};
  msg.utime = std::llround(t * 1e6);
  for (int id : ids) msg.drones.push_back(truth_of(id, t));
  msg.num_drones = int32_t(msg.drones.size());
  return msg;
}

TEST(TruthTimeline, ReproducesCubicMotionBetweenSamplesAndSlerpsTheAttitude) {
  TruthTimeline truth;
  ASSERT_TRUE(truth.add(frame(1.0, {1, 2})));
  ASSERT_TRUE(truth.add(frame(1.5, {1, 2})));
  ASSERT_TRUE(truth.add(frame(2.0, {1})));
  EXPECT_EQ(truth.ids(), (std::vector<int>{1, 2}));
  EXPECT_DOUBLE_EQ(truth.span_s(), 1.0);
  for (double t : {1.0, 1.1, 1.25, 1.5, 1.73, 2.0}) {
    const auto d = truth.drone_at(1, std::llround(t * 1e6));
    ASSERT_TRUE(d) << t;
    EXPECT_LT((d->position - position(t)).norm(), 1e-9) << t;  // Hermite is exact on cubics
    EXPECT_LT((d->velocity - velocity(t)).norm(), 1e-9) << t;
    const double yaw = 2 * std::atan2(d->attitude.z(), d->attitude.w());
    EXPECT_NEAR(yaw, 0.5 * t, 1e-9) << t;
    EXPECT_LT((d->pose().translation() - position(t)).norm(), 1e-9);
  }
  // Drone 2 is missing from the last sample: not interpolated towards it, nor listed there.
  EXPECT_TRUE(truth.drone_at(2, 1'400'000));
  EXPECT_FALSE(truth.drone_at(2, 1'600'000));
  EXPECT_EQ(truth.at(1'600'000)->size(), 1u);
  EXPECT_EQ(truth.at(1'400'000)->size(), 2u);
  // Outside the samples nothing is guessed.
  EXPECT_FALSE(truth.at(999'999));
  EXPECT_FALSE(truth.drone_at(1, 2'000'001));
  EXPECT_FALSE(truth.drone_at(3, 1'200'000));
}

TEST(TruthTimeline, RefusesSamplesOutOfOrderOrNotFinite) {
  TruthTimeline truth;
  ASSERT_TRUE(truth.add(frame(1.0, {1})));
  EXPECT_FALSE(truth.add(frame(1.0, {1})));
  EXPECT_FALSE(truth.add(frame(0.5, {1})));
  mpcde::world_truth_t bad = frame(1.5, {1});
  bad.drones[0].velocity[1] = NAN;
  EXPECT_FALSE(truth.add(bad));
  mpcde::world_truth_t no_attitude = frame(1.5, {1});
  for (double& q : no_attitude.drones[0].pose.orientation) q = 0;
  EXPECT_FALSE(truth.add(no_attitude));
  EXPECT_TRUE(truth.add(frame(1.5, {1})));
  EXPECT_EQ(truth.last_utime(), 1'500'000);
}

}  // namespace
