// Random numbers that are the same on every standard library: std::mt19937_64 is specified
// bit for bit, its distributions are not. Used by the forest, the cameras' noise and the
// encounter generator.
#pragma once

#include <random>

namespace mpcde::sim::detail {

// The top 53 bits as a double in [0, 1).
inline double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

inline double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * uniform01(rng); }

}  // namespace mpcde::sim::detail
