// What every module checks of the inputs they share, so that all of them refuse the same
// messages in the same words, and the fixed-rate schedule of module-time outputs.
#pragma once

#include "mpcde/mission_v3_t.hpp"
#include "mpcde/odometry_t.hpp"

#include <cstdint>
#include <limits>
#include <optional>
#include <string>

namespace mpcde {

bool is_finite3(const double* v);

// What no drone of this framework does, so that no plan is made of it: a finite but absurd input
// (a speed of 1e300 m/s, an acceleration limit of 1e-300 m/s^2) made a stop of infinite duration.
inline constexpr double kMaxPlausibleDistanceM = 1e5;       // |position|, |goal| per axis
inline constexpr double kMaxPlausibleSpeedMps = 100;        // |velocity|, the speed limit
inline constexpr double kMaxPlausibleAccelerationMps2 = 100;
inline constexpr double kMaxPlausibleYawRateRadS = 100;     // the yaw-rate limit
inline constexpr double kMaxPlausibleClearanceM = 100;      // C_s
inline constexpr double kMinPlausibleLimit = 1e-3;          // every limit above (m/s, m/s^2, rad/s, m)

// Whether each of V's three components is within BOUND of 0.
bool within(const double* v, double bound);

// Why odometry cannot be used after one stamped LAST_UTIME, "" when it can: a non-finite or
// implausible pose or velocity, or time going backwards.
std::string odometry_problem(const odometry_t& msg, int64_t last_utime);

// Odometry a module may use, message by message: what odometry_problem() accepts, at a position
// the drone can have reached from the last accepted one. A position farther from it than
// kMaxPlausibleSpeedMps allows over their time apart, plus kOdometryJumpSlackM, is a corrupted
// estimate (no drone here flies 2 m in 10 ms) and is refused, unless kOdometryJumpConfirmations
// messages in a row agree with each other there: an estimator that relocalised is followed after
// them. (A corrupted position otherwise within the bounds flew a drone out of them, issue 20.)
// The time apart counts for at most kOdometryJumpMaxGapS: a stamp corrupted far ahead must not
// widen the reach to where its corrupted position lies (after a longer gap a drone flies on at
// once up to 11 m from where it was, farther after the confirmations). Jumps agree with each
// other only in time order, so copies of one corrupted message confirm nothing.
inline constexpr double kOdometryJumpSlackM = 1.0;
inline constexpr double kOdometryJumpMaxGapS = 0.1;
inline constexpr int kOdometryJumpConfirmations = 5;

class OdometryGate {
 public:
  // Why MSG cannot be used, "" when it can; then it is the last accepted.
  std::string check(const odometry_t& msg);

 private:
  std::optional<odometry_t> accepted_;   // the last accepted
  std::optional<odometry_t> jumped_;     // the last refused jump
  int agreeing_ = 0;                     // jumps in a row that agree with each other
};

// Why a mission cannot be flown, "" when it can: a non-finite or implausible goal, speed or
// acceleration, yaw-rate limits or a swarm clearance outside the plausible ranges, a negative goal
// tolerance; with has_geofence, a fence that is not finite and plausible, is empty on an axis or
// leaves the goal outside.
std::string mission_problem(const mission_v3_t& msg);

// An output due at a fixed rate of message time. Scheduled rather than spaced, so that the rate
// holds whatever the rate and jitter of the input it rides on; after a gap of more than a period
// the schedule starts again from the input.
class RateSchedule {
 public:
  // Throws std::invalid_argument unless RATE_HZ is positive and finite.
  explicit RateSchedule(double rate_hz);
  // Whether an output is due at UTIME; when it is, the next one is scheduled.
  bool due(int64_t utime);

 private:
  double rate_hz_;
  int64_t next_utime_ = std::numeric_limits<int64_t>::min();
};

}  // namespace mpcde
