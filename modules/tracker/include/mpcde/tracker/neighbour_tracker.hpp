// Multi-target tracking of neighbouring drones (paper Sec. IV-B): one constant-velocity filter per
// neighbour, Hungarian association on Mahalanobis costs (d^2 + ln det S) inside a chi-square gate
// on d^2 and on the distance a neighbour can fly, tentative tracks confirmed by repeated hits,
// occlusion hold and pruning.
#pragma once

#include "mpcde/geometry/camera_model.hpp"
#include "mpcde/tracker/cv_filter.hpp"

#include <cstdint>
#include <optional>
#include <vector>

namespace mpcde::tracker {

struct TrackerConfig {
  FilterConfig filter;
  double gate_chi2 = 9.348;            // squared Mahalanobis gate; 3-dof 0.975 (paper reading R1)
  int confirm_hits = 4;                // hits that make a tentative track a neighbour
  double tentative_timeout_s = 0.12;   // a tentative track unseen this long is dropped (clutter)
  double hold_s = 0.6;                 // t_hold: a confirmed track unseen this long is UNSEEN
  // t_drop: a confirmed track is pruned once it went undetected this long while the camera
  // looked where it should be (every frame counts when the camera's pose is not known).
  double drop_s = 1.0;
  // A confirmed track out of the camera's view is not evidence of absence, so it coasts, but
  // for this long unseen at most, and never less than drop_s (s; not in the paper, see the
  // README's Decisions).
  double max_coast_s = 3.0;
  geometry::CameraModel camera;  // which frames should have seen a track
  // rad: a track counts as in view this far inside the field of view's edges (a neighbour at
  // the edge is partly outside the image and not reliably detected)
  double view_edge_margin_rad = 10 * M_PI / 180;
  double initial_speed_std_mps = 3.0;  // velocity uncertainty of a new track
  // m/s: no neighbour flies faster. A detection farther from where a track was last seen than
  // this speed could carry it (plus both positions' uncertainty) is outside that track's gate,
  // however much the track's covariance grew while it coasted; no track's speed exceeds it.
  double max_target_speed_mps = 4.0;
  // No more tracks than this are held: a measurement that would start one more starts none (a
  // flood of detections cannot grow the tracker, nor the Hungarian problem, without bound).
  int max_tracks = 64;
};

enum class TrackStatus { kTentative, kActive, kUnseen };

struct Measurement {
  Eigen::Vector3d position;    // m, in W
  Eigen::Matrix3d covariance;  // m^2, symmetric positive definite
};

struct Track {
  int id;
  TrackStatus status;
  ConstantVelocityFilter filter;  // state at the tracker's time
  int64_t last_seen_utime;        // us, time of the last associated measurement
  int hits;                       // associated measurements so far
  Eigen::Vector3d last_seen_position = Eigen::Vector3d::Zero();  // m, the filter's, after it
  double last_seen_spread = 0;  // m, sqrt of the trace of its position covariance then
  int64_t missed_in_view_utime = 0;  // us since last seen in frames whose view held the track

  bool confirmed() const { return status != TrackStatus::kTentative; }
};

class NeighbourTracker {
 public:
  explicit NeighbourTracker(const TrackerConfig& config);

  // One detector frame at UTIME, taken by a camera at CAMERA_POSE (optical frame -> W; nullopt
  // if not known): propagates every track to UTIME, associates MEASUREMENTS (confirmed tracks
  // first, then tentative ones with what is left), updates, starts tentative tracks from
  // unmatched measurements, confirms, flags UNSEEN and prunes.
  // UTIME must be later than the previous frame's (std::invalid_argument otherwise). Returns how
  // many measurements started no track because max_tracks were held.
  int update(int64_t utime, const std::vector<Measurement>& measurements,
             const std::optional<Eigen::Isometry3d>& camera_pose = std::nullopt);

  const std::vector<Track>& tracks() const { return tracks_; }
  // Time of the last frame; meaningful once has_frame().
  int64_t utime() const { return utime_; }
  bool has_frame() const { return has_frame_; }

 private:
  // Associates the tracks selected by WANT_CONFIRMED with the measurements not yet taken
  // (TAKEN[m] false), updates the matched ones and marks their measurements taken.
  void associate_and_update(bool want_confirmed, const std::vector<Measurement>& measurements,
                            std::vector<bool>& taken);
  // Returns how many measurements found the tracker full.
  int start_tracks(const std::vector<Measurement>& measurements, const std::vector<bool>& taken);
  // Adds the time since the previous frame to each undetected confirmed track the frame's view
  // held (every one without CAMERA_POSE).
  void count_misses(int64_t dt_utime, const std::optional<Eigen::Isometry3d>& camera_pose);
  void flag_and_prune();
  // Records T as seen now, where its filter is.
  void mark_seen(Track& t) const;
  // Whether M lies within the distance track T's neighbour can have flown since it was seen.
  bool reachable(const Track& t, const Measurement& m) const;

  TrackerConfig config_;
  std::vector<Track> tracks_;
  int64_t utime_ = 0;
  bool has_frame_ = false;
  int next_id_ = 1;
};

}  // namespace mpcde::tracker
