// The map of a forest flight, rendered by the simulator's camera, published by the shell and
// rebuilt by a consumer: the rebuilt map answers every query as the mapper's own does.
#include "mpcde/depth_mapper/depth_mapper_module.hpp"
#include "mpcde/depth_mapper/test_support.hpp"
#include "mpcde/eval/forest_flight.hpp"

#include "mpcde/runtime/channels.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace mpcde;
using namespace mpcde::depth_mapper;
using namespace mpcde::depth_mapper::test_support;
using mpcde::local_map::GridGeometry;
using mpcde::local_map::LocalMap;

TEST(DepthMapperRoundTrip, PublishedMapRebuildsToTheMappersOwnQueries) {
  const ForestFlight flight(11);
  Bus bus("memq://");
  DepthMapperModule::Params params;
  DepthMapperModule mapper({bus, 1}, params);
  MapCollector published;
  bus.lcm().subscribe(channels::kLocalMap, &MapCollector::on_map, &published);
  std::mt19937_64 rng(5);
  // 31 frames (2 s): the last one is published.
  for (std::size_t n = 0; n <= 30; ++n) {
    const auto& sample = flight.samples()[n];
    const odometry_t odometry = odometry_at(sample.utime, sample.body_to_world.translation());
    bus.lcm().publish(channels::kOdometry, &odometry);
    const depth_image_t image = flight.message_of(flight.render(sample, rng), sample);
    bus.lcm().publish(channels::kDepth, &image);
    bus.drain();
  }
  ASSERT_FALSE(published.maps.empty());
  ASSERT_EQ(published.maps.back().utime, flight.samples()[30].utime);
  EXPECT_EQ(mapper.status().messages_rejected, 0);

  const local_map::LocalMap own = mapper.local_map();
  const local_map::LocalMap rebuilt = local_map::LocalMap::from_message(published.maps.back(), params.inflation_radius_m);
  ASSERT_EQ(rebuilt.cells(), own.cells());
  const local_map::GridGeometry& g = own.geometry();
  EXPECT_EQ(rebuilt.geometry().origin, g.origin);
  std::mt19937 pick(2);
  std::uniform_real_distribution<double> u(-0.1, 1.1);  // also a little outside the window
  const Eigen::Vector3d extent = g.size.cast<double>() * g.resolution;
  for (int n = 0; n < 2000; ++n) {
    const Eigen::Vector3d p = g.origin + Eigen::Vector3d(u(pick), u(pick), u(pick)).cwiseProduct(extent);
    const Eigen::Vector3d q = g.origin + Eigen::Vector3d(u(pick), u(pick), u(pick)).cwiseProduct(extent);
    ASSERT_EQ(rebuilt.state_at(p), own.state_at(p));
    ASSERT_EQ(rebuilt.obstacle_distance(p).distance, own.obstacle_distance(p).distance);
    ASSERT_EQ(rebuilt.obstacle_distance(p).gradient, own.obstacle_distance(p).gradient);
    ASSERT_EQ(rebuilt.free_distance(p).distance, own.free_distance(p).distance);
    ASSERT_EQ(rebuilt.free_distance(p).gradient, own.free_distance(p).gradient);
    ASSERT_EQ(rebuilt.segment_free(p, q), own.segment_free(p, q));
  }
  // The flight so far shows free space ahead: some segments must be free.
  const Eigen::Vector3d here = flight.samples()[30].body_to_world.translation();
  EXPECT_TRUE(rebuilt.segment_free(here, here + Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_LT(published.maps.back().getEncodedSize(), 256 * 1024);
}
