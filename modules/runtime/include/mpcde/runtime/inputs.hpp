// What every module checks of the inputs they share, so that all of them refuse the same
// messages in the same words, and the fixed-rate schedule of module-time outputs.
#pragma once

#include "mpcde/mission_v2_t.hpp"
#include "mpcde/odometry_t.hpp"

#include <cstdint>
#include <limits>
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

// Why a mission cannot be flown, "" when it can: a non-finite or implausible goal, speed or
// acceleration, yaw-rate limits or a swarm clearance outside the plausible ranges, a negative goal
// tolerance.
std::string mission_problem(const mission_v2_t& msg);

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
