#include "mpcde/yaw_planner/bearing_watch.hpp"

#include "mpcde/yaw_planner/yaw_math.hpp"

#include "mpcde/runtime/messages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mpcde::yaw_planner {
namespace {

constexpr int64_t kNever = std::numeric_limits<int64_t>::min();

}  // namespace

BearingWatch::BearingWatch(double horizontal_fov_rad, WatchParams params) : params_(params) {
  if (!(horizontal_fov_rad > 0 && horizontal_fov_rad < 2 * M_PI) || params.bearings < 4 ||
      !(params.dwell_s >= 0) || !(params.lead_s >= 0) || !(params.known_lead_s >= 0) ||
      !(params.max_offset_rad >= 0)) {
    throw std::invalid_argument(
        "bearing watch: field of view in (0, 2 pi), at least 4 bearings, dwell, leads and offset "
        "at least 0");
  }
  bin_width_ = 2 * M_PI / params.bearings;
  in_view_rad_ = std::max(0.0, 0.5 * horizontal_fov_rad - 0.5 * bin_width_);
  reach_margin_rad_ = std::max(0.0, in_view_rad_ - bin_width_);
  seen_utime_.assign(params.bearings, kNever);
  in_view_since_.assign(params.bearings, kNever);
}

double BearingWatch::centre(int bin) const { return wrap_angle((bin + 0.5) * bin_width_); }

int BearingWatch::bin_of(double bearing) const {
  double a = std::fmod(bearing, 2 * M_PI);
  if (a < 0) a += 2 * M_PI;
  return std::min(int(a / bin_width_), params_.bearings - 1);
}

void BearingWatch::record(int64_t utime, double yaw) {
  const int64_t dwell_us = seconds_to_utime(params_.dwell_s);
  for (int b = 0; b < params_.bearings; ++b) {
    if (std::abs(yaw_difference(centre(b), yaw)) > in_view_rad_) {
      in_view_since_[b] = kNever;
      continue;
    }
    if (in_view_since_[b] == kNever) in_view_since_[b] = utime;
    if (utime - in_view_since_[b] >= dwell_us) seen_utime_[b] = utime;
  }
}

double BearingWatch::time_left_of_bin(const WatchSituation& w, int bin) const {
  const double closing =
      w.neighbour_speed_mps + w.speed_mps * std::cos(yaw_difference(centre(bin), w.heading));
  if (!(closing > 0)) return std::numeric_limits<double>::infinity();
  if (seen_utime_[bin] == kNever) return -std::numeric_limits<double>::infinity();
  return std::max(0.0, w.range_m - w.clearance_m) / closing -
         utime_to_seconds(w.now - seen_utime_[bin]);
}

double BearingWatch::time_left_s(const WatchSituation& situation, double bearing) const {
  return time_left_of_bin(situation, bin_of(bearing));
}

double BearingWatch::aim(double bearing, double heading, double reach_rad) const {
  // Centred, the look takes in the bearings either side of it too.
  return wrap_angle(heading + std::clamp(yaw_difference(bearing, heading), -reach_rad, reach_rad));
}

std::optional<WatchNeed> BearingWatch::most_urgent(const WatchSituation& w) const {
  // What the view along the heading holds, and how long it can be left.
  auto ahead = [&](int b) { return std::abs(yaw_difference(centre(b), w.heading)) <= in_view_rad_; };
  double ahead_left = std::numeric_limits<double>::infinity();
  for (int b = 0; b < params_.bearings; ++b) {
    if (ahead(b)) ahead_left = std::min(ahead_left, time_left_of_bin(w, b));
  }
  std::optional<WatchNeed> best;
  double best_turn = 0;
  for (int b = 0; b < params_.bearings; ++b) {
    const double bearing = centre(b);
    if (std::abs(yaw_difference(bearing, w.heading)) - reach_margin_rad_ > w.reach_rad) continue;
    const double left = time_left_of_bin(w, b);
    if (!(left < params_.lead_s)) continue;
    const double aimed = aim(bearing, w.heading, w.reach_rad);
    const double turn = std::abs(yaw_difference(aimed, w.current_yaw));
    if (!ahead(b) && w.yaw_rate_rad_s > 0) {
      const double back = std::abs(yaw_difference(w.heading, aimed));
      if ((turn + back) / w.yaw_rate_rad_s + params_.dwell_s > ahead_left) continue;
    }
    if (!best || left < best->time_left_s || (left == best->time_left_s && turn < best_turn)) {
      best = WatchNeed{bearing, left};
      best_turn = turn;
    }
  }
  return best;
}

}  // namespace mpcde::yaw_planner
