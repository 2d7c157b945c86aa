// The last few messages of one stream, looked up by the capture time nearest another's: pairs each
// RGB image with the depth image taken closest to it (depth 15 Hz, RGB 25 Hz in simulation).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <utility>

namespace mpcde::detector {

template <class T>
class NearestInTime {
 public:
  explicit NearestInTime(std::size_t capacity) : capacity_(capacity) {}

  // Keeps VALUE, forgetting the oldest arrival beyond capacity.
  void push(int64_t utime, T value) {
    entries_.emplace_back(utime, std::move(value));
    if (entries_.size() > capacity_) entries_.pop_front();
  }

  // The entry whose utime is nearest UTIME (the newer one on a tie), or nullptr when none lies
  // within MAX_GAP_US of it.
  const T* nearest(int64_t utime, int64_t max_gap_us) const {
    const std::pair<int64_t, T>* best = nullptr;
    int64_t best_gap = 0;
    for (const auto& entry : entries_) {
      const int64_t gap = entry.first > utime ? entry.first - utime : utime - entry.first;
      if (gap > max_gap_us) continue;
      if (!best || gap < best_gap || (gap == best_gap && entry.first > best->first)) {
        best = &entry;
        best_gap = gap;
      }
    }
    return best ? &best->second : nullptr;
  }

 private:
  std::size_t capacity_;
  std::deque<std::pair<int64_t, T>> entries_;
};

}  // namespace mpcde::detector
