// Wall-clock stamps for procman's messages: supervision of real processes lives in real time,
// unlike the modules, whose only clock is message utime.
#pragma once

#include <chrono>
#include <cstdint>

namespace mpcde::procman {

// Microseconds since the Unix epoch.
inline int64_t wall_utime_now() {
  using namespace std::chrono;
  return duration_cast<microseconds>(system_clock::now().time_since_epoch()).count();
}

}  // namespace mpcde::procman
