// The yaw planner's watch on the directions round the drone (not in the paper; issue 19): how
// long ago the camera last saw each bearing, and which bearing needs a look before a neighbour
// unseen there could have come within reach.
//
// When the camera held a bearing in view it saw out to its range (a neighbour there would have
// been tracked). Since then a neighbour just beyond range may have closed in at up to
//   closing(b) = v_n + v cos(b - heading),
// v_n the neighbour's speed (the drone's own limit: the swarm flies under one) and v the drone's
// speed along its heading. The time the bearing leaves before such a neighbour could be within
// the clearance C_s is
//   T(b) = (range - C_s) / closing(b) - age(b),
// and a bearing needs a look when T(b) falls below the lead. Bearings behind the drone, closing
// at or below 0, never do. Never seen: T = -infinity.
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

namespace mpcde::yaw_planner {

struct WatchParams {
  int bearings = 72;             // bins round the drone (5 degrees)
  double dwell_s = 0.2;          // s a bearing stays in view to count as seen (the tracker
                                 // confirms a neighbour on 4 detections at 25 Hz)
  double lead_s = 0.5;           // s: look when an unseen neighbour could be in reach this soon
  double known_lead_s = 1.5;     // s: the same for a tracked neighbour lost from view (the
                                 // planner's rule: it turns, sees, and the optimiser replans)
  bool empty_bearings = true;    // look at bearings no track is at (false: only at tracked
                                 // neighbours lost from view)
  // rad: under a tight margin a look turns at most this far off the heading (60 degrees: the
  // way ahead leaves the 85-degree image for a moment, the sides come into it out to 98 degrees)
  double max_offset_rad = 60 * M_PI / 180;
  // Beyond the angle that keeps the way ahead in the image, a look turns only as far as it can
  // turn out, dwell and turn back within the decision margin (false: always to max_offset_rad).
  bool bound_by_margin = false;
};

// What the watch judges with, at one cycle.
struct WatchSituation {
  int64_t now = 0;                   // us
  double heading = 0;                // rad, in W, of the trajectory
  double current_yaw = 0;            // rad, in W, of the camera
  double reach_rad = 0;              // the most a look may turn off the heading
  double yaw_rate_rad_s = 0;           // rad/s the camera turns at
  double speed_mps = 0;              // v: the drone's, along the heading
  double neighbour_speed_mps = 0;    // v_n
  double range_m = 0;                // how far a look sees a neighbour
  double clearance_m = 0;            // C_s
};

// The bearing the camera needs to see.
struct WatchNeed {
  double bearing = 0;      // rad, in W
  double time_left_s = 0;  // T(b); -infinity: never seen
};

class BearingWatch {
 public:
  // Throws std::invalid_argument on a field of view outside (0, 2 pi), fewer than 4 bearings or
  // a negative dwell, lead or offset.
  BearingWatch(double horizontal_fov_rad, WatchParams params);

  // The camera looked along YAW (rad, in W) at UTIME. Call every cycle: a bearing counts as seen
  // after dwell_s in view without a break.
  void record(int64_t utime, double yaw);

  // The bearing with the least time left, below the lead, among those the camera can hold in
  // view (a bin inside the image's edge) while turning at most REACH_RAD off the heading, and
  // can look at and turn back from, at YAW_RATE_RPS and with the dwell, before the bearings
  // the view along the heading holds run out of time (what is ahead is not given up for a
  // flank: at speed a look aside may not fit); ties go to the one nearest CURRENT_YAW. nullopt:
  // nothing needs a look.
  std::optional<WatchNeed> most_urgent(const WatchSituation& situation) const;

  // The yaw along BEARING, or as near to it as REACH_RAD off HEADING allows.
  double aim(double bearing, double heading, double reach_rad) const;

  // T(b) of the bearing bin holding BEARING, as most_urgent computes it.
  double time_left_s(const WatchSituation& situation, double bearing) const;

 private:
  double centre(int bin) const;
  int bin_of(double bearing) const;
  double time_left_of_bin(const WatchSituation& situation, int bin) const;

  WatchParams params_;
  double bin_width_;
  // rad: a bearing this close to the optical axis is in view (its bin's centre half a bin inside
  // the image's edge); one a bin further inside at the reach's end is within reach.
  double in_view_rad_, reach_margin_rad_;
  std::vector<int64_t> seen_utime_;     // per bin; kNever before the first look
  std::vector<int64_t> in_view_since_;  // per bin; kNever while out of view
};

}  // namespace mpcde::yaw_planner
