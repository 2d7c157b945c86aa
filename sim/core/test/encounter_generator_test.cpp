// The generated scenarios, read back by the scenario parser and measured on what they contain:
// the families' promises are checked on the drones' starts, goals, speeds and the obstacles.
#include "mpcde/sim/encounter_generator.hpp"
#include "mpcde/sim/scenario.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

using namespace mpcde::sim;

namespace {

Scenario generated(const std::string& family, uint64_t seed, double speed = 1.0) {
  return parse_scenario(generate_encounter(family, seed, speed), family + ".yaml");
}

Eigen::Vector2d xy(const Eigen::Vector3d& p) { return p.head<2>(); }
Eigen::Vector2d direction(const DroneSpec& d) { return (xy(d.goal) - xy(d.start)).normalized(); }
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// The bearing of P seen from drone D at its start, against its initial yaw (rad, in [0, pi]).
double bearing(const DroneSpec& d, const Eigen::Vector3d& p) {
  const Eigen::Vector2d v = xy(p) - xy(d.start);
  const double a = std::atan2(v.y(), v.x()) - d.yaw;
  return std::abs(std::remainder(a, 2 * M_PI));
}

}  // namespace

TEST(EncounterGenerator, EveryFamilyWritesValidSeparatedScenariosWithRoomToArrive) {
  for (const std::string& family : encounter_families()) {
    for (const double speed : {0.5, 1.0, 2.0}) {
      for (uint64_t seed = 1; seed <= 40; ++seed) {
        SCOPED_TRACE(family + " seed " + std::to_string(seed) + " at " + std::to_string(speed));
        Scenario s;
        ASSERT_NO_THROW(s = generated(family, seed, speed));
        EXPECT_EQ(s.pilot, "mpcde");
        EXPECT_EQ(s.comm.model, CommModel::kDenied);
        EXPECT_DOUBLE_EQ(s.vehicle.max_vel_mps, speed);
        double slowest = 0;
        for (std::size_t i = 0; i < s.drones.size(); ++i) {
          const DroneSpec& a = s.drones[i];
          slowest = std::max(slowest, (a.goal - a.start).norm() / a.max_vel_mps);
          for (std::size_t j = 0; j < i; ++j) {
            EXPECT_GE((a.start - s.drones[j].start).norm(), 1.5);
            EXPECT_GE((a.goal - s.drones[j].goal).norm(), 1.5);
          }
        }
        EXPECT_GE(s.duration_s, 2.5 * slowest + 10 - 0.05);  // the file's figures are rounded
        // The forest: none at seeds 1, 5, 9, ...; some pillars at the others.
        const std::size_t walls = family == "corridor" ? 2 : 0;
        if (seed % 4 == 1) {
          EXPECT_EQ(s.obstacles.size(), walls);
        } else {
          EXPECT_GT(s.obstacles.size(), walls + 3);
        }
      }
    }
  }
}

TEST(EncounterGenerator, SameSeedSameFileOtherSeedOtherLayout) {
  for (const std::string& family : encounter_families()) {
    EXPECT_EQ(generate_encounter(family, 7, 1.0), generate_encounter(family, 7, 1.0)) << family;
    EXPECT_NE(generated(family, 7).drones[0].goal, generated(family, 8).drones[0].goal) << family;
  }
  EXPECT_NE(generated("crossing", 3).drones[0].start, generated("converging", 3).drones[0].start);
}

TEST(EncounterGenerator, RefusesUnknownFamiliesAndBadSpeeds) {
  EXPECT_THROW(generate_encounter("spiral", 1, 1.0), std::invalid_argument);
  EXPECT_THROW(generate_encounter("circle", 1, 0.0), std::invalid_argument);
  EXPECT_THROW(generate_encounter("circle", 1, std::nan("")), std::invalid_argument);
}

TEST(EncounterGenerator, CrossingPathsMeetAtOnePointWithinASecond) {
  double least_angle = M_PI, most_angle = 0;
  std::set<std::size_t> sizes;
  for (uint64_t seed = 1; seed <= 100; ++seed) {
    for (const double speed : {0.5, 2.0}) {
      const Scenario s = generated("crossing", seed, speed);
      sizes.insert(s.drones.size());
      const DroneSpec& first = s.drones[0];
      for (std::size_t i = 1; i < s.drones.size(); ++i) {
        const DroneSpec& d = s.drones[i];
        const double angle = std::acos(std::clamp(direction(first).dot(direction(d)), -1.0, 1.0));
        least_angle = std::min(least_angle, angle);
        most_angle = std::max(most_angle, angle);
        // The point on both lines (skipped when nearly parallel: they share the line), between
        // the first's start and goal, and the other's arrival there within 1 s of the first's.
        const double denom = cross(direction(first), direction(d));
        if (std::abs(denom) < 0.05) continue;
        const Eigen::Vector2d w = xy(d.start) - xy(first.start);
        const double t_first = cross(w, direction(d)) / denom;  // m along the first's path
        const Eigen::Vector2d meet = xy(first.start) + t_first * direction(first);
        const double t_other = (meet - xy(d.start)).dot(direction(d));
        EXPECT_GT(t_first, 0);
        EXPECT_LT(t_first, (first.goal - first.start).norm());
        EXPECT_LT((xy(d.start) + t_other * direction(d) - meet).norm(), 1e-3);
        EXPECT_LE(std::abs(t_other / d.max_vel_mps - t_first / first.max_vel_mps), 1.0 + 1e-3)
            << "seed " << seed;
      }
    }
  }
  EXPECT_LT(least_angle, 20 * M_PI / 180);
  EXPECT_GT(most_angle, 160 * M_PI / 180);
  EXPECT_EQ(sizes, (std::set<std::size_t>{2, 3}));
}

TEST(EncounterGenerator, ConvergingDronesFaceOneWayAndSwapSides) {
  int abreast = 0;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    const Scenario s = generated("converging", seed);
    const DroneSpec& first = s.drones[0];
    const Eigen::Vector2d ahead(std::cos(first.yaw), std::sin(first.yaw)), left(-ahead.y(), ahead.x());
    bool level = true;
    for (std::size_t i = 1; i < s.drones.size(); ++i) {
      const DroneSpec& a = s.drones[i - 1];
      const DroneSpec& b = s.drones[i];
      EXPECT_NEAR(std::remainder(b.yaw - first.yaw, 2 * M_PI), 0, 1e-3);
      const double gap = (xy(b.start) - xy(a.start)).dot(left);
      EXPECT_GE(std::abs(gap), 1.5 - 1e-3);
      EXPECT_LE(std::abs(gap), 4.0 + 1e-3);
      // The goals' side order is the starts' reversed: their paths cross.
      EXPECT_LT(gap * (xy(b.goal) - xy(a.goal)).dot(left), 0) << "seed " << seed;
      level = level && std::abs((xy(b.start) - xy(a.start)).dot(ahead)) < 1e-3;
    }
    if (!level) continue;
    ++abreast;
    // Abreast: every other drone is outside each camera's horizontal field of view.
    for (const DroneSpec& a : s.drones) {
      for (const DroneSpec& b : s.drones) {
        if (a.id != b.id) {
          EXPECT_GT(bearing(a, b.start), 0.5 * s.camera.depth.hfov_deg * M_PI / 180);
        }
      }
    }
  }
  EXPECT_GT(abreast, 15);
  EXPECT_LT(abreast, 45);
}

TEST(EncounterGenerator, OvertakingFollowerIsFasterBehindAndEndsBeyond) {
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const Scenario s = generated("overtaking", seed, 2.0);
    ASSERT_EQ(s.drones.size(), 2u);
    const DroneSpec& follower = s.drones[0];
    const DroneSpec& leader = s.drones[1];
    EXPECT_DOUBLE_EQ(follower.max_vel_mps, 2.0);
    EXPECT_GE(leader.max_vel_mps, 0.35 * 2.0 - 1e-3);
    EXPECT_LE(leader.max_vel_mps, 0.6 * 2.0 + 1e-3);
    const Eigen::Vector2d way = direction(follower);
    EXPECT_GT((xy(leader.start) - xy(follower.start)).dot(way), 1.9);
    EXPECT_GT((xy(follower.goal) - xy(leader.goal)).dot(way), 1.9);
    EXPECT_GT(direction(leader).dot(way), 0.99);
    // The follower reaches the leader before the leader is at its goal.
    const double catch_up = (xy(leader.start) - xy(follower.start)).dot(way) /
                            (follower.max_vel_mps - leader.max_vel_mps);
    EXPECT_LT(catch_up, (leader.goal - leader.start).norm() / leader.max_vel_mps);
  }
}

TEST(EncounterGenerator, CorridorDronesMeetHeadOnBetweenWallsFreeOfPillars) {
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const Scenario s = generated("corridor", seed);
    ASSERT_GE(s.obstacles.size(), 2u);
    const World world(s.bounds, s.obstacles);
    const World walls(s.bounds, {s.obstacles[0], s.obstacles[1]});
    // The width between the walls' faces, measured at the corridor's middle.
    const double width = walls.footprint_distance({0, 0}) * 2;
    EXPECT_GE(width, 2.5 - 1e-6);
    EXPECT_LE(width, 4.0 + 1e-6);
    EXPECT_NEAR(world.footprint_distance({0, 0}), walls.footprint_distance({0, 0}), 1e-9)
        << "no pillar nearer the corridor's middle than its walls";
    EXPECT_LT(direction(s.drones[0]).dot(direction(s.drones[1])), -0.95);
  }
}

TEST(EncounterGenerator, CircleSwapsAntipodalPoints) {
  std::set<std::size_t> sizes;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    const Scenario s = generated("circle", seed);
    sizes.insert(s.drones.size());
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const DroneSpec& d : s.drones) centre += d.start / double(s.drones.size());
    for (const DroneSpec& d : s.drones) {
      EXPECT_LT((d.start + d.goal - 2 * centre).norm(), 1e-2);
      EXPECT_NEAR((d.start - centre).norm(), (s.drones[0].start - centre).norm(), 1e-2);
    }
  }
  EXPECT_EQ(*sizes.begin(), 4u);
  EXPECT_EQ(*sizes.rbegin(), 10u);
}

TEST(EncounterGenerator, RandomSwarmsOfTwoToEightCrossTheForest) {
  std::set<std::size_t> sizes;
  for (uint64_t seed = 1; seed <= 60; ++seed) {
    const Scenario s = generated("random", seed);
    sizes.insert(s.drones.size());
    for (const DroneSpec& d : s.drones) EXPECT_GT((d.goal - d.start).norm(), 5.9);
  }
  EXPECT_EQ(*sizes.begin(), 2u);
  EXPECT_EQ(*sizes.rbegin(), 8u);
}
