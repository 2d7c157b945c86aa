#include "mpcde/tracker/tracker_module.hpp"

#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/track_list_t.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mpcde;
using mpcde::tracker::TrackerModule;

namespace {

constexpr int64_t kFrameUs = 40000;

detection_t detection_at(const Eigen::Vector3d& p) {
  detection_t d{};
  d.score = 0.9f;
  d.depth_m = 3.0f;
  for (int a = 0; a < 3; ++a) d.position[a] = p[a];
  for (int a = 0; a < 3; ++a) d.position_covariance[4 * a] = 0.01;  // (0.1 m)^2 on the diagonal
  return d;
}

detection_list_t list_at(int64_t utime, std::vector<detection_t> detections) {
  detection_list_t msg{};
  msg.utime = utime;
  msg.camera_pose = make_pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  set_array(msg.detections, msg.num_detections, std::move(detections));
  return msg;
}

struct TrackListener {
  std::vector<track_list_t> heard;
  void on_tracks(const lcm::ReceiveBuffer*, const std::string&, const track_list_t* msg) {
    heard.push_back(*msg);
  }
};

// A tracker on an in-process bus, fed DETECTIONS, heard on TRACKS.
struct Harness {
  Bus bus{"memq://"};
  TrackerModule module{{bus, 1}, TrackerModule::Params{}};
  TrackListener listener;
  Harness() { bus.lcm().subscribe(channels::kTracks, &TrackListener::on_tracks, &listener); }
  void send(const detection_list_t& msg) {
    bus.lcm().publish(channels::kDetections, &msg);
    bus.drain();
  }
};

}  // namespace

TEST(TrackerModule, PublishesAConfirmedTrackAfterRepeatedHits) {
  Harness h;
  const int hits = TrackerModule::Params{}.tracker.confirm_hits;
  for (int k = 0; k < hits; ++k) {
    h.send(list_at(k * kFrameUs, {detection_at(Eigen::Vector3d(1 + 0.04 * k, 2, 1.5))}));
    ASSERT_EQ(h.listener.heard.size(), std::size_t(k + 1));  // one TRACKS per detection list
    const track_list_t& tracks = h.listener.heard.back();
    EXPECT_EQ(tracks.utime, k * kFrameUs);
    ASSERT_EQ(tracks.num_tracks, 1);
    EXPECT_EQ(tracks.tracks[0].hits, k + 1);
    EXPECT_EQ(tracks.tracks[0].status,
              k + 1 < hits ? track_t::STATUS_TENTATIVE : track_t::STATUS_ACTIVE);
  }
  const track_t& confirmed = h.listener.heard.back().tracks[0];
  EXPECT_NEAR(confirmed.position[0], 1 + 0.04 * (hits - 1), 0.05);
  EXPECT_GT(confirmed.velocity[0], 0.2);  // heading towards +x at 1 m/s
  EXPECT_EQ(confirmed.last_seen_utime, (hits - 1) * kFrameUs);
  for (double c : confirmed.covariance) EXPECT_TRUE(std::isfinite(c));

  // An empty list still answers: the track propagated to its time.
  h.send(list_at(hits * kFrameUs, {}));
  EXPECT_EQ(h.listener.heard.back().utime, hits * kFrameUs);
  EXPECT_EQ(h.listener.heard.back().tracks[0].last_seen_utime, (hits - 1) * kFrameUs);
  EXPECT_EQ(h.module.status().messages_rejected, 0);
}

TEST(TrackerModule, RejectsBadInputAndCountsItWithTracksIntact) {
  Harness h;
  for (int k = 0; k < 5; ++k) {
    h.send(list_at(k * kFrameUs, {detection_at(Eigen::Vector3d(0.04 * k, 0, 1))}));
  }
  ASSERT_EQ(h.module.tracker().tracks().size(), 1u);
  const auto before = h.module.tracker().tracks()[0];
  const std::size_t published = h.listener.heard.size();

  // Time going backwards, and standing still: the whole list is rejected, nothing changes.
  h.send(list_at(2 * kFrameUs, {detection_at(Eigen::Vector3d(5, 5, 5))}));
  h.send(list_at(4 * kFrameUs, {detection_at(Eigen::Vector3d(5, 5, 5))}));
  EXPECT_EQ(h.module.status().messages_rejected, 2);
  EXPECT_EQ(h.listener.heard.size(), published);
  ASSERT_EQ(h.module.tracker().tracks().size(), 1u);
  EXPECT_EQ(h.module.tracker().tracks()[0].filter.state(), before.filter.state());
  EXPECT_EQ(h.module.tracker().tracks()[0].filter.covariance(), before.filter.covariance());

  // Bad detections are dropped with a warning each; the valid one in the same list is used.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  detection_t nan_position = detection_at(Eigen::Vector3d(0.2, 0, 1));
  nan_position.position[1] = nan;
  detection_t infinite_covariance = detection_at(Eigen::Vector3d(3, 0, 1));
  infinite_covariance.position_covariance[4] = inf;
  detection_t nan_covariance = detection_at(Eigen::Vector3d(3, 0, 1));
  nan_covariance.position_covariance[2] = nan;
  detection_t indefinite_covariance = detection_at(Eigen::Vector3d(3, 0, 1));
  indefinite_covariance.position_covariance[8] = -0.01;
  h.send(list_at(5 * kFrameUs, {nan_position, infinite_covariance, nan_covariance,
                                indefinite_covariance, detection_at(Eigen::Vector3d(0.2, 0, 1))}));
  EXPECT_EQ(h.module.status().warnings, 4);
  EXPECT_EQ(h.module.status().messages_rejected, 2);
  ASSERT_EQ(h.listener.heard.size(), published + 1);
  const track_list_t& tracks = h.listener.heard.back();
  ASSERT_EQ(tracks.num_tracks, 1);  // no track started from a bad detection
  EXPECT_EQ(tracks.tracks[0].id, before.id);
  EXPECT_EQ(tracks.tracks[0].hits, before.hits + 1);
  EXPECT_EQ(tracks.tracks[0].status, track_t::STATUS_ACTIVE);
  for (double v : tracks.tracks[0].position) EXPECT_TRUE(std::isfinite(v));
  for (double c : tracks.tracks[0].covariance) EXPECT_TRUE(std::isfinite(c));
}

TEST(TrackerModule, AFloodOfDetectionsGrowsNeitherTheTracksNorTheWork) {
  Harness h;
  const TrackerModule::Params defaults;
  // A list longer than max_detections is rejected whole, counted.
  std::vector<detection_t> flood;
  for (int i = 0; i <= defaults.max_detections; ++i) {
    flood.push_back(detection_at(Eigen::Vector3d(0.5 * i, 0, 1)));
  }
  h.send(list_at(kFrameUs, flood));
  EXPECT_EQ(h.module.status().messages_rejected, 1);
  EXPECT_TRUE(h.listener.heard.empty());
  EXPECT_TRUE(h.module.tracker().tracks().empty());

  // Lists within it, every detection far from every other one and from every earlier frame's:
  // each would start a track, but no more than max_tracks are held; what is refused is counted.
  flood.resize(defaults.max_detections);
  int64_t warnings = 0;
  for (int frame = 2; frame < 6; ++frame) {
    for (int i = 0; i < int(flood.size()); ++i) {
      flood[i] = detection_at(Eigen::Vector3d(0.5 * i, 10.0 * frame, 1));
    }
    h.send(list_at(frame * kFrameUs, flood));
    EXPECT_LE(int(h.module.tracker().tracks().size()), defaults.tracker.max_tracks);
    if (frame > 2) {  // the first such list fills the tracker; the next ones find it full
      EXPECT_GT(h.module.status().warnings, warnings) << "frame " << frame;
    }
    warnings = h.module.status().warnings;
  }
  EXPECT_EQ(int(h.module.tracker().tracks().size()), defaults.tracker.max_tracks);
  EXPECT_EQ(h.module.status().messages_rejected, 1);
  // Once the clutter's tentative tracks time out, the tracker takes new detections again.
  const int64_t later = 6 * kFrameUs + seconds_to_utime(defaults.tracker.tentative_timeout_s);
  h.send(list_at(later, {detection_at(Eigen::Vector3d(0, -5, 1))}));
  EXPECT_EQ(h.module.status().warnings, warnings);
  ASSERT_EQ(h.module.tracker().tracks().size(), 1u);
}

TEST(TrackerModule, ALinesCameraPoseDecidesWhichUndetectedTracksAreMissed) {
  // Two neighbours tracked for 0.4 s by a camera looking along +x of W, one 2 m ahead, one 2 m
  // to the left (outside the view); then nothing is detected for 1.5 s while the camera keeps
  // looking along +x: the one ahead was missed and is pruned at t_drop; the one beside was out
  // of view, so it coasts.
  Harness h;
  const pose_t camera = make_pose(Eigen::Vector3d(0, 0, 1),
                                  Eigen::Quaterniond(geometry::body_to_optical_rotation()));
  const Eigen::Vector3d ahead(2, 0, 1), beside(0, 2, 1);
  int64_t utime = 0;
  for (; utime < 400000; utime += kFrameUs) {
    detection_list_t msg = list_at(utime, {detection_at(ahead), detection_at(beside)});
    msg.camera_pose = camera;
    h.send(msg);
  }
  ASSERT_EQ(h.module.tracker().tracks().size(), 2u);
  for (; utime < 1900000; utime += kFrameUs) {
    detection_list_t msg = list_at(utime, {});
    msg.camera_pose = camera;
    h.send(msg);
  }
  ASSERT_EQ(h.listener.heard.back().num_tracks, 1);
  EXPECT_NEAR(h.listener.heard.back().tracks[0].position[1], 2, 0.1);
  EXPECT_EQ(h.listener.heard.back().tracks[0].status, track_t::STATUS_UNSEEN);
  EXPECT_EQ(h.module.status().warnings, 0);

  // Lists whose camera pose is not finite (or its orientation not a unit quaternion) are still
  // used, each with a counted warning; not
  // knowing where the camera looked, the tracker counts each such frame as a miss (the paper's
  // rule): the coasting track goes once those frames pass t_drop.
  int blind_frames = 0;
  while (!h.module.tracker().tracks().empty() && blind_frames < 100) {
    detection_list_t blind = list_at(utime, {});
    blind.camera_pose = camera;
    blind.camera_pose.orientation[0] =
        blind_frames % 2 ? std::numeric_limits<double>::quiet_NaN() : 3.0;
    h.send(blind);
    utime += kFrameUs;
    ++blind_frames;
  }
  EXPECT_EQ(h.module.status().warnings, blind_frames);
  EXPECT_EQ(h.module.status().messages_rejected, 0);
  EXPECT_EQ(blind_frames, 26);  // the first frame after 1 s of misses, 40 ms apart
}

TEST(TrackerModule, AMarginThatLeavesNoViewIsRefused) {
  TrackerModule::Params params;
  params.view_edge_margin_deg = 30;  // over half of the 58 deg vertical field: nothing is in view
  EXPECT_THROW(params.tracker_config(), std::invalid_argument);
  params.view_edge_margin_deg = 28;
  EXPECT_NO_THROW(params.tracker_config());
  // The parameters of a configuration keep its angles.
  mpcde::tracker::TrackerConfig config;
  config.camera.horizontal_fov_rad = 1.0;
  config.view_edge_margin_rad = 0.1;
  const auto kept = TrackerModule::Params::with(config).tracker_config();
  EXPECT_NEAR(kept.camera.horizontal_fov_rad, 1.0, 1e-12);
  EXPECT_NEAR(kept.view_edge_margin_rad, 0.1, 1e-12);
}
