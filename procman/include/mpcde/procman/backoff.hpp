// Respawn back-off: the wait before restarting a command that has crashed grows by a factor with
// each consecutive crash, up to a cap, so that a command that cannot run does not spin.
#pragma once

namespace mpcde::procman {

struct BackoffSpec {
  double initial_s = 0.5;  // wait after the first crash of a series
  double max_s = 30.0;     // no wait is longer
  double factor = 2.0;     // each consecutive crash multiplies the wait by this
};

class Backoff {
 public:
  // A run longer than this is stable: the next crash starts a new series at initial_s.
  static constexpr double kStableRunS = 10.0;

  explicit Backoff(BackoffSpec spec = {}) : spec_(spec) {}

  // The wait before respawning a command that has just crashed after running RAN_S seconds.
  double next_delay(double ran_s);
  // Forgets the crashes so far (an operator started the command by hand).
  void reset() { consecutive_crashes_ = 0; }

  const BackoffSpec& spec() const { return spec_; }

 private:
  BackoffSpec spec_;
  int consecutive_crashes_ = 0;
  double last_delay_s_ = 0.0;
};

}  // namespace mpcde::procman
