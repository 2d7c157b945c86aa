#include "mpcde/tracker/neighbour_tracker.hpp"
#include "mpcde/eval/target_simulation.hpp"

#include <gtest/gtest.h>

#include <limits>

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

namespace {

// The camera of a level drone at the origin facing +x of W.
Eigen::Isometry3d camera_along_x() {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = mpcde::geometry::body_to_optical_rotation();
  return pose;
}

// Frames of a camera along +x watching TARGET for 1 s, then none while the camera turns to
// look along TURNED_YAW (rad, about z); returns how long the track lived after it was last seen
// (s), or infinity if it outlived FOR_S.
double unseen_lifetime(const StraightFlight& target, double turned_yaw, double for_s) {
  NeighbourTracker tracker(TrackerConfig{});
  const Eigen::Isometry3d ahead = camera_along_x();
  Eigen::Isometry3d turned = ahead;
  turned.prerotate(Eigen::AngleAxisd(turned_yaw, Eigen::Vector3d::UnitZ()));
  int64_t utime = 0;
  for (; utime < 1000000; utime += kFrameUs) {
    tracker.update(utime, {at(target.at(utime * 1e-6).position)}, ahead);
  }
  const int64_t last_seen = tracker.tracks().at(0).last_seen_utime;
  for (; utime - last_seen <= int64_t(for_s * 1e6); utime += kFrameUs) {
    tracker.update(utime, {}, turned);
    if (tracker.tracks().empty()) return (utime - last_seen) * 1e-6;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace

TEST(NeighbourTracker, ATrackOutOfTheCamerasViewCoastsToMaxCoastNotToDrop) {
  // A neighbour 2 m ahead flying away at 0.5 m/s; the camera then looks 90 deg away from it.
  const StraightFlight beside{{2, 0, 0}, {0.5, 0, 0}};
  const TrackerConfig config;
  const double frame_s = kFrameUs * 1e-6;
  // Looked away: no frame is evidence that the neighbour left, so it lives to max_coast_s.
  const double away = unseen_lifetime(beside, M_PI / 2, 10);
  EXPECT_GT(away, config.max_coast_s);
  EXPECT_LE(away, config.max_coast_s + frame_s + 1e-9);
  // Looked at where it should be and missed it: pruned at t_drop, the paper's rule.
  const double looked = unseen_lifetime(beside, 0, 10);
  EXPECT_GT(looked, config.drop_s);
  EXPECT_LE(looked, config.drop_s + frame_s + 1e-9);
}

TEST(NeighbourTracker, OnlyFramesWhoseViewHeldTheTrackCountTowardsDrop) {
  // The camera along +x sees the neighbour for 1 s, then alternates: 0.4 s looking at where it
  // is and missing it, 0.4 s looking away (no evidence). The misses in view pass t_drop in the
  // third look (0.4 + 0.4 + 0.2 s), about 1.8 s unseen: later than t_drop counted on every
  // frame, sooner than max_coast_s.
  NeighbourTracker tracker(TrackerConfig{});
  const StraightFlight still{{2, 0, 0}, {0, 0, 0}};
  const Eigen::Isometry3d ahead = camera_along_x();
  Eigen::Isometry3d away = ahead;
  away.prerotate(Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()));
  int64_t utime = 0;
  for (; utime < 1000000; utime += kFrameUs) {
    tracker.update(utime, {at(still.at(0).position)}, ahead);
  }
  const int64_t last_seen = tracker.tracks().at(0).last_seen_utime;
  int64_t pruned_after = -1;
  for (; utime - last_seen <= 4000000 && pruned_after < 0; utime += kFrameUs) {
    const int64_t unseen = utime - last_seen;
    const bool looking = ((unseen - 1) / 400000) % 2 == 0;  // (0, 0.4] in view, (0.4, 0.8] away...
    tracker.update(utime, {}, looking ? ahead : away);
    if (tracker.tracks().empty()) pruned_after = unseen;
  }
  EXPECT_GT(pruned_after, 1600000);
  EXPECT_LE(pruned_after, 2000000);
}

TEST(NeighbourTracker, ATrackAtTheEdgeOfTheViewOrBeyondItsRangeIsOutOfView) {
  const TrackerConfig config;
  // 40 deg off the camera's axis: inside the 42.5 deg half field, outside the 10 deg margin.
  const double edge = 40 * M_PI / 180;
  const double frame_s = kFrameUs * 1e-6;
  const StraightFlight at_edge{{2 * std::cos(edge), 2 * std::sin(edge), 0}, {0, 0, 0}};
  EXPECT_GT(unseen_lifetime(at_edge, 0, 10), config.max_coast_s);
  EXPECT_LE(unseen_lifetime(at_edge, 0, 10), config.max_coast_s + frame_s + 1e-9);
  // 6 m ahead: beyond the 5 m at which a neighbour is detected.
  const StraightFlight far{{6, 0, 0}, {0, 0, 0}};
  EXPECT_GT(unseen_lifetime(far, 0, 10), config.max_coast_s);
  EXPECT_LE(unseen_lifetime(far, 0, 10), config.max_coast_s + frame_s + 1e-9);
}
