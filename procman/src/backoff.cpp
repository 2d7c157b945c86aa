#include "mpcde/procman/backoff.hpp"

#include <algorithm>

namespace mpcde::procman {

double Backoff::next_delay(double ran_s) {
  if (ran_s > kStableRunS) reset();
  // Multiplying the previous wait (rather than taking factor^n) cannot overflow however long the
  // series runs.
  last_delay_s_ = consecutive_crashes_ == 0 ? spec_.initial_s : last_delay_s_ * spec_.factor;
  last_delay_s_ = std::min(last_delay_s_, spec_.max_s);
  ++consecutive_crashes_;
  return last_delay_s_;
}

}  // namespace mpcde::procman
