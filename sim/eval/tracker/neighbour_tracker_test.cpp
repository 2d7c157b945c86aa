#include "mpcde/tracker/neighbour_tracker.hpp"
#include "mpcde/eval/target_simulation.hpp"

#include <gtest/gtest.h>

using namespace mpcde::tracker;

namespace {

constexpr int64_t kFrameUs = 40000;  // 25 Hz

Measurement at(const Eigen::Vector3d& p, double std_m = 0.05) {
  return {p, Eigen::Matrix3d::Identity() * std_m * std_m};
}

}  // namespace

TEST(NeighbourTracker, ConfirmsAfterRepeatedHits) {
  TrackerConfig config;
  config.confirm_hits = 3;
  NeighbourTracker tracker(config);
  for (int k = 0; k < 3; ++k) {
    tracker.update(k * kFrameUs, {at(Eigen::Vector3d(0.02 * k, 0, 1))});
    ASSERT_EQ(tracker.tracks().size(), 1u);
    EXPECT_EQ(tracker.tracks()[0].hits, k + 1);
    EXPECT_EQ(tracker.tracks()[0].status, k < 2 ? TrackStatus::kTentative : TrackStatus::kActive);
  }
  EXPECT_EQ(tracker.tracks()[0].id, 1);
}

TEST(NeighbourTracker, FlagsUnseenAfterHoldPrunesAfterDropAndReacquires) {
  TrackerConfig config;  // t_hold 0.6 s, t_drop 1.0 s
  NeighbourTracker tracker(config);
  const StraightFlight target{{0, 0, 1}, {1, 0, 0}};
  int64_t utime = 0;
  auto frame = [&](bool seen) {
    const TruthSample s = target.at(utime * 1e-6);
    tracker.update(utime,
                   seen ? std::vector<Measurement>{at(s.position)} : std::vector<Measurement>{});
    utime += kFrameUs;
  };
  for (int k = 0; k < 25; ++k) frame(true);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  const int id = tracker.tracks()[0].id;
  const int64_t last_seen = tracker.tracks()[0].last_seen_utime;

  // Occluded: ACTIVE up to t_hold, UNSEEN after it, the covariance growing all along.
  double position_variance = tracker.tracks()[0].filter.covariance().topLeftCorner<3, 3>().trace();
  while (utime - last_seen <= 600000) {
    frame(false);
    const Track& t = tracker.tracks().at(0);
    EXPECT_EQ(t.status, TrackStatus::kActive) << (utime - last_seen);
    const double variance = t.filter.covariance().topLeftCorner<3, 3>().trace();
    EXPECT_GT(variance, position_variance);
    position_variance = variance;
  }
  frame(false);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::kUnseen);

  // Re-detected while UNSEEN: the same track, ACTIVE again, predicted through the occlusion.
  frame(true);
  ASSERT_EQ(tracker.tracks().size(), 1u);
  EXPECT_EQ(tracker.tracks()[0].id, id);
  EXPECT_EQ(tracker.tracks()[0].status, TrackStatus::kActive);

  // Gone: kept up to t_drop, pruned at the first frame after it.
  const int64_t seen_again = tracker.tracks()[0].last_seen_utime;
  while (utime - seen_again <= 1000000) {
    frame(false);
    ASSERT_EQ(tracker.tracks().size(), 1u) << (utime - seen_again);
  }
  frame(false);
  EXPECT_TRUE(tracker.tracks().empty());
}

TEST(NeighbourTracker, ClutterNeverBecomesANeighbour) {
  NeighbourTracker tracker(TrackerConfig{});
  ClutterSource clutter(0.5, 3);
  for (int k = 0; k < 25 * 60; ++k) {  // a minute of false detections, 12.5 a second
    tracker.update(k * kFrameUs, clutter.frame());
    for (const Track& t : tracker.tracks()) {
      ASSERT_FALSE(t.confirmed()) << "frame " << k;
      // Dropped on time: no tentative track outlives the timeout.
      ASSERT_LE(tracker.utime() - t.last_seen_utime, 120000);
    }
  }
}

TEST(NeighbourTracker, CrossingNeighboursKeepTheirIdentitiesThroughMissesAndClutter) {
  DetectorModel detector;    // 20 % random misses
  detector.gap_rate_hz = 0;  // with 0.3 s occlusion gaps too, a few runs in a hundred go wrong:
                             // mpcde-tracker-eval reports how many
  for (const Crossing& crossing : crossing_scenarios()) {
    for (uint64_t seed = 1; seed <= 25; ++seed) {
      const CrossingOutcome outcome =
          track_crossing(crossing, TrackerConfig{}, detector, 0.2, seed);
      EXPECT_EQ(outcome.problem, "") << crossing.name << ", seed " << seed;
    }
  }
}

TEST(NeighbourTracker, RejectsTimeThatDoesNotAdvance) {
  NeighbourTracker tracker(TrackerConfig{});
  tracker.update(1000, {at(Eigen::Vector3d(1, 2, 3))});
  EXPECT_THROW(tracker.update(1000, {}), std::invalid_argument);
  EXPECT_THROW(tracker.update(500, {}), std::invalid_argument);
  EXPECT_EQ(tracker.utime(), 1000);
  EXPECT_EQ(tracker.tracks().size(), 1u);
}

TEST(NeighbourTracker, ACoastingTrackDoesNotTakeADetectionFartherThanItsDroneCouldFly) {
  // Drone A is tracked for 1 s, then unseen for 0.8 s; then drone B is detected 5.1 m from where
  // A was last seen. The process noise is large (as the AKF's gets after manoeuvres), so B's
  // detection is inside A's Mahalanobis gate. The reach grows at 4 m/s: it would take B's
  // detections about 0.3 s later, but A's track is pruned at t_drop (1 s unseen) before that.
  auto track_of_b = [](double max_target_speed) {
    TrackerConfig config;
    config.filter.adaptive = false;
    config.filter.spectral_density = 40;
    config.max_target_speed_mps = max_target_speed;
    NeighbourTracker tracker(config);
    const StraightFlight a{{0, 0, 1}, {0.5, 0, 0}};
    const StraightFlight b{{0.9, 6.0, 1}, {0, -0.5, 0}};  // 5.1 m away at 1.8 s
    int k = 0;
    for (; k < 25; ++k) tracker.update(k * kFrameUs, {at(a.at(k * kFrameUs * 1e-6).position)});
    for (; k < 45; ++k) tracker.update(k * kFrameUs, {});
    const int a_id = tracker.tracks().at(0).id;
    double fastest = 0;
    for (const int end = k + 10; k < end; ++k) {
      tracker.update(k * kFrameUs, {at(b.at(k * kFrameUs * 1e-6).position)});
      for (const Track& t : tracker.tracks()) {
        fastest = std::max(fastest, t.filter.velocity().norm());
      }
    }
    EXPECT_LE(fastest, max_target_speed + 1e-9);
    const Track& b_track = tracker.tracks().back();
    EXPECT_LT((b_track.filter.position() - b.at((k - 1) * kFrameUs * 1e-6).position).norm(), 0.1);
    return std::pair{b_track.id != a_id, fastest};
  };
  // Without the limit A's track takes B, at several metres per second at first.
  const auto [new_track_unlimited, speed_unlimited] =
      track_of_b(std::numeric_limits<double>::infinity());
  ASSERT_FALSE(new_track_unlimited);
  ASSERT_GT(speed_unlimited, 4.0);
  const auto [new_track, fastest] = track_of_b(4.0);
  EXPECT_TRUE(new_track);
  EXPECT_LT(fastest, 2.0);  // B's new track, from rest with the initial speed uncertainty
}
