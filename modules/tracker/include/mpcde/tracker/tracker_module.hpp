// The tracker's LCM shell: DETECTIONS in, TRACKS out after every detection list.
#pragma once

#include "mpcde/tracker/neighbour_tracker.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"

namespace mpcde::tracker {

struct Params {
  TrackerConfig tracker;
  int max_detections = 64;
  void declare(ParamSet& p);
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
