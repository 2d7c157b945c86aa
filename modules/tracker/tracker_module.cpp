#include "mpcde/tracker/tracker_module.hpp"

#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/track_list_t.hpp"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mpcde::tracker {
namespace {

// Relative asymmetry a detector's covariance may have from rounding.
constexpr double kSymmetryTolerance = 1e-6;

using RowMajor3d = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
using RowMajor6d = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;

// Why DETECTION cannot be used, or "" if it can.
std::string defect_of(const detection_t& detection) {
  const Eigen::Map<const Eigen::Vector3d> position(detection.position);
  const Eigen::Map<const RowMajor3d> covariance(detection.position_covariance);
  if (!position.allFinite()) return "non-finite position";
  if (!covariance.allFinite()) return "non-finite position covariance";
  if ((covariance - covariance.transpose()).norm() > kSymmetryTolerance * covariance.norm()) {
    return "asymmetric position covariance";
  }
  if (Eigen::LLT<Eigen::Matrix3d>(covariance).info() != Eigen::Success) {
    return "position covariance not positive definite";
  }
  return "";
}

int8_t status_code(TrackStatus status) {
  switch (status) {
    case TrackStatus::kTentative: return track_t::STATUS_TENTATIVE;
    case TrackStatus::kActive: return track_t::STATUS_ACTIVE;
    case TrackStatus::kUnseen: return track_t::STATUS_UNSEEN;
  }
  return track_t::STATUS_TENTATIVE;
}

}  // namespace

void Params::declare(ParamSet& p) {
  FilterConfig& f = tracker.filter;
  p.add("adaptive_process_noise", f.adaptive,
        "adapt Q by covariance matching (AKF); false: fixed white-acceleration Q (plain KF)");
  p.add("process_noise_psd", f.spectral_density, "m^2/s^3", 1e-4, 1e4,
        "white-acceleration spectral density: the plain KF's Q and the AKF's starting Q");
  p.add("akf_ema_weight", f.ema_weight_new, "", 0, 1,
        "weight of the newest covariance-matching estimate of Q (paper alpha_EMA)");
  p.add("akf_floor_psd", f.floor_spectral_density, "m^2/s^3", 0, 1e4,
        "the AKF's Q is at least the white-acceleration Q of this density");
  p.add("akf_ceiling_psd", f.ceiling_spectral_density, "m^2/s^3", 1e-3, 1e6,
        "cap on the adapted Q's velocity block, per axis and second");
  p.add("gate_chi2", tracker.gate_chi2, "", 0.1, 100,
        "gate on the squared Mahalanobis distance (3-dof chi-square; 9.348 = 0.975)");
  p.add("confirm_hits", tracker.confirm_hits, "", 1, 100,
        "associated detections that confirm a tentative track");
  p.add("tentative_timeout_s", tracker.tentative_timeout_s, "s", 0, 10,
        "a tentative track unseen for longer is dropped");
  p.add("hold_s", tracker.hold_s, "s", 0, 10,
        "t_hold: a confirmed track unseen for longer is flagged UNSEEN");
  p.add("drop_s", tracker.drop_s, "s", 0, 60,
        "t_drop: a confirmed track undetected for longer while the camera looked where it "
        "should be is pruned");
  p.add("max_coast_s", tracker.max_coast_s, "s", 0, 60,
        "a confirmed track out of the camera's view is kept, unseen for this long at most");
  p.add("horizontal_fov_deg", horizontal_fov_deg, "deg", 1, 179,
        "camera's horizontal field of view: which frames should have seen a track");
  p.add("vertical_fov_deg", vertical_fov_deg, "deg", 1, 179, "camera's vertical field of view");
  p.add("camera_range_m", tracker.camera.range_m, "m", 0.1, 100,
        "neighbours farther are not detected: out of view");
  p.add("view_edge_margin_deg", view_edge_margin_deg, "deg", 0, 45,
        "a track counts as in view this far inside the field of view's edges");
  p.add("initial_speed_std_mps", tracker.initial_speed_std_mps, "m/s", 0.01, 100,
        "velocity standard deviation of a new track");
  p.add("max_target_speed_mps", tracker.max_target_speed_mps, "m/s", 0.1, 100,
        "no neighbour is faster: a detection farther from where a track was last seen than "
        "this speed could carry it is outside the gate; every track's speed is held to it");
  p.add("max_tracks", tracker.max_tracks, "", 1, 1000,
        "tracks held at most; a detection that would start one more starts none (counted)");
  p.add("max_detections", max_detections, "", 1, 1000,
        "a detection list with more detections is rejected whole (no camera image holds that "
        "many drones)");
}

Params Params::with(const TrackerConfig& config) {
  Params p;
  p.tracker = config;
  p.horizontal_fov_deg = config.camera.horizontal_fov_rad / geometry::kDegree;
  p.vertical_fov_deg = config.camera.vertical_fov_rad / geometry::kDegree;
  p.view_edge_margin_deg = config.view_edge_margin_rad / geometry::kDegree;
  return p;
}

TrackerConfig Params::tracker_config() const {
  TrackerConfig c = tracker;
  c.camera.horizontal_fov_rad = horizontal_fov_deg * geometry::kDegree;
  c.camera.vertical_fov_rad = vertical_fov_deg * geometry::kDegree;
  c.view_edge_margin_rad = view_edge_margin_deg * geometry::kDegree;
  if (2 * view_edge_margin_deg >= std::min(horizontal_fov_deg, vertical_fov_deg)) {
    throw std::invalid_argument("tracker: view_edge_margin_deg must be under half of each field "
                                "of view (no frame would ever count as a miss)");
  }
  return c;
}

TrackerModule::TrackerModule(ModuleContext context, Params params)
    : Module("tracker", context),
      tracker_(params.tracker_config()),
      max_detections_(params.max_detections) {
  subscribe(channels::kDetections, &TrackerModule::on_detections);
}

void TrackerModule::on_detections(const detection_list_t& msg) {
  if (tracker_.has_frame() && msg.utime <= tracker_.utime()) {
    throw BadInput("detection list time did not advance (" + std::to_string(msg.utime) +
                   " us after " + std::to_string(tracker_.utime()) + " us)");
  }
  if (msg.num_detections > max_detections_) {
    throw BadInput("detection list of " + std::to_string(msg.num_detections) +
                   " detections (max_detections " + std::to_string(max_detections_) + ")");
  }
  std::vector<Measurement> measurements;
  for (int i = 0; i < msg.num_detections; ++i) {
    const detection_t& d = msg.detections[i];
    const std::string defect = defect_of(d);
    if (!defect.empty()) {
      // The rest of the list is still a valid frame.
      warn(std::string(channels::kDetections) + ": detection " + std::to_string(i) +
           " dropped: " + defect);
      continue;
    }
    measurements.push_back({Eigen::Map<const Eigen::Vector3d>(d.position),
                            Eigen::Map<const RowMajor3d>(d.position_covariance)});
  }
  std::optional<Eigen::Isometry3d> camera_pose;
  if (is_usable_pose(msg.camera_pose)) {
    camera_pose = to_isometry(msg.camera_pose);
  } else {
    // The detections carry their own world positions; only which tracks were missed is unknown.
    warn(std::string(channels::kDetections) +
         ": non-finite camera pose or non-unit orientation; every track counts as in view");
  }
  if (const int refused = tracker_.update(msg.utime, measurements, camera_pose); refused > 0) {
    warn(std::string(channels::kDetections) + ": " + std::to_string(refused) +
         " detection(s) started no track: max_tracks tracks held");
  }
  publish_tracks();
}

void TrackerModule::publish_tracks() {
  track_list_t out{};
  out.utime = tracker_.utime();
  std::vector<track_t> tracks;
  for (const Track& t : tracker_.tracks()) {
    track_t m{};
    m.id = t.id;
    m.status = status_code(t.status);
    Eigen::Map<Eigen::Vector3d>(m.position) = t.filter.position();
    Eigen::Map<Eigen::Vector3d>(m.velocity) = t.filter.velocity();
    Eigen::Map<RowMajor6d>(m.covariance) = t.filter.covariance();
    m.last_seen_utime = t.last_seen_utime;
    m.hits = t.hits;
    tracks.push_back(m);
  }
  set_array(out.tracks, out.num_tracks, std::move(tracks));
  publish(channels::kTracks, out);
}

}  // namespace mpcde::tracker
