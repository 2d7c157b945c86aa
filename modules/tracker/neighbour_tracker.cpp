#include "mpcde/tracker/neighbour_tracker.hpp"

#include "mpcde/tracker/hungarian.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mpcde::tracker {
namespace {

double seconds_between(int64_t from_utime, int64_t to_utime) {
  return double(to_utime - from_utime) * 1e-6;
}

}  // namespace

NeighbourTracker::NeighbourTracker(const TrackerConfig& config) : config_(config) {}

int NeighbourTracker::update(int64_t utime, const std::vector<Measurement>& measurements,
                             const std::optional<Eigen::Isometry3d>& camera_pose) {
  if (has_frame_ && utime <= utime_) {
    throw std::invalid_argument("NeighbourTracker::update: time did not advance");
  }
  const int64_t dt_utime = has_frame_ ? utime - utime_ : 0;
  if (has_frame_) {
    const double dt = seconds_between(utime_, utime);
    for (Track& t : tracks_) t.filter.predict(dt);
  }
  utime_ = utime;
  has_frame_ = true;

  // Confirmed tracks choose first, so a tentative track (possibly clutter) cannot take a
  // neighbour's detection.
  std::vector<bool> taken(measurements.size(), false);
  associate_and_update(true, measurements, taken);
  associate_and_update(false, measurements, taken);
  count_misses(dt_utime, camera_pose);
  // Pruned first, so that the cap on tracks counts the live ones (new tracks are not pruned).
  flag_and_prune();
  return start_tracks(measurements, taken);
}

void NeighbourTracker::associate_and_update(bool want_confirmed,
                                            const std::vector<Measurement>& measurements,
                                            std::vector<bool>& taken) {
  std::vector<Track*> rows;
  for (Track& t : tracks_) {
    if (t.confirmed() == want_confirmed) rows.push_back(&t);
  }
  std::vector<int> cols;
  for (int m = 0; m < int(measurements.size()); ++m) {
    if (!taken[m]) cols.push_back(m);
  }
  if (rows.empty() || cols.empty()) return;

  Eigen::MatrixXd cost(rows.size(), cols.size());
  for (int r = 0; r < int(rows.size()); ++r) {
    for (int c = 0; c < int(cols.size()); ++c) {
      const Measurement& m = measurements[cols[c]];
      const Innovation in = rows[r]->filter.innovation(m.position, m.covariance);
      // Mahalanobis distance plus ln det S, i.e. the innovation's negative log-likelihood: with
      // d^2 alone a track coasting through an occlusion, its covariance inflated, would take a
      // neighbour's detection that its own track finds only a little farther.
      cost(r, c) = in.squared_mahalanobis <= config_.gate_chi2 && reachable(*rows[r], m)
                       ? in.squared_mahalanobis + in.log_determinant
                       : kForbidden;
    }
  }
  const std::vector<int> assigned = solve_assignment(cost);
  for (int r = 0; r < int(rows.size()); ++r) {
    if (assigned[r] < 0) continue;
    const Measurement& m = measurements[cols[assigned[r]]];
    Track& t = *rows[r];
    t.filter.update(m.position, m.covariance);
    ++t.hits;
    t.filter.limit_speed(config_.max_target_speed_mps);
    mark_seen(t);
    if (t.confirmed() || t.hits >= config_.confirm_hits) t.status = TrackStatus::kActive;
    taken[cols[assigned[r]]] = true;
  }
}

int NeighbourTracker::start_tracks(const std::vector<Measurement>& measurements,
                                   const std::vector<bool>& taken) {
  int refused = 0;
  for (int m = 0; m < int(measurements.size()); ++m) {
    if (taken[m]) continue;
    if (int(tracks_.size()) >= config_.max_tracks) {
      ++refused;
      continue;
    }
    const TrackStatus status =
        config_.confirm_hits <= 1 ? TrackStatus::kActive : TrackStatus::kTentative;
    Track t{next_id_++, status,
            ConstantVelocityFilter(measurements[m].position, measurements[m].covariance,
                                   config_.initial_speed_std_mps, config_.filter),
            utime_, 1};
    mark_seen(t);
    tracks_.push_back(std::move(t));
  }
  return refused;
}

void NeighbourTracker::mark_seen(Track& t) const {
  t.last_seen_utime = utime_;
  t.missed_in_view_utime = 0;
  t.last_seen_position = t.filter.position();
  t.last_seen_spread = std::sqrt(t.filter.covariance().topLeftCorner<3, 3>().trace());
}

bool NeighbourTracker::reachable(const Track& t, const Measurement& m) const {
  // Conservative: the traces bound each position's largest standard deviation.
  const double reach = config_.max_target_speed_mps * seconds_between(t.last_seen_utime, utime_) +
                       std::sqrt(config_.gate_chi2) *
                           (t.last_seen_spread + std::sqrt(m.covariance.trace()));
  return (m.position - t.last_seen_position).norm() <= reach;
}

void NeighbourTracker::count_misses(int64_t dt_utime,
                                    const std::optional<Eigen::Isometry3d>& camera_pose) {
  for (Track& t : tracks_) {
    if (!t.confirmed() || t.last_seen_utime == utime_) continue;
    if (!camera_pose || geometry::in_camera_view(config_.camera, *camera_pose, t.filter.position(),
                                                 config_.view_edge_margin_rad)) {
      t.missed_in_view_utime += dt_utime;
    }
  }
}

void NeighbourTracker::flag_and_prune() {
  for (Track& t : tracks_) {
    if (t.confirmed() && seconds_between(t.last_seen_utime, utime_) > config_.hold_s) {
      t.status = TrackStatus::kUnseen;
    }
  }
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) {
                                 const double unseen_s = seconds_between(t.last_seen_utime, utime_);
                                 if (!t.confirmed()) return unseen_s > config_.tentative_timeout_s;
                                 return t.missed_in_view_utime * 1e-6 > config_.drop_s ||
                                        unseen_s > std::max(config_.drop_s, config_.max_coast_s);
                               }),
                tracks_.end());
}

}  // namespace mpcde::tracker
