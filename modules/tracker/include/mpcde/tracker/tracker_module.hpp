// The tracker's LCM shell: DETECTIONS in, TRACKS out after every detection list.
#pragma once

#include "mpcde/geometry/angles.hpp"
#include "mpcde/tracker/neighbour_tracker.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"

namespace mpcde::tracker {

struct Params {
  TrackerConfig tracker;  // its angles are set from the degrees below
  int max_detections = 64;
  double horizontal_fov_deg = tracker.camera.horizontal_fov_rad / geometry::kDegree;
  double vertical_fov_deg = tracker.camera.vertical_fov_rad / geometry::kDegree;
  double view_edge_margin_deg = tracker.view_edge_margin_rad / geometry::kDegree;
  void declare(ParamSet& p);
  // Parameters that give CONFIG, its angles included.
  static Params with(const TrackerConfig& config);
  // TRACKER with the angles above. Throws std::invalid_argument on a margin that leaves no view.
  TrackerConfig tracker_config() const;
};

class TrackerModule : public Module {
 public:
  using Params = tracker::Params;
  TrackerModule(ModuleContext context, Params params);

  const NeighbourTracker& tracker() const { return tracker_; }

 private:
  void on_detections(const detection_list_t& msg);
  void publish_tracks();

  NeighbourTracker tracker_;
  int max_detections_;
};

}  // namespace mpcde::tracker
