// The RGB camera's texture coordinates, value noise and bytes, a row's at a time, by code compiled
// once per instruction set (mpcde/cpu_build). Every build gives the same bits: the same integer
// hashing, and per value the same double operations in the same order; the builds differ only
// in how many values they take at once.
#pragma once

#include "mpcde/cpu_build/cpu_build.hpp"

#include <cstdint>

namespace mpcde::sim::texture {

// Hash of a lattice point to [0, 1); one multiply-xorshift round is plenty for texture. Its
// 53 bits, h >> 11, are what lattice() scales. (Static, as every function here: an inline one of
// external linkage that a build's file did not inline would be emitted in that build's
// instructions for every caller; cpu_build's check_shared_code.sh.)
static inline uint64_t lattice_bits(int64_t x, int64_t y, uint64_t seed) {
  uint64_t h = seed ^ (uint64_t(x) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(y) * 0xC2B2AE3D27D4EB4Full);
  h ^= h >> 32, h *= 0xBF58476D1CE4E5B9ull, h ^= h >> 29;
  return h >> 11;
}
static inline double lattice(int64_t x, int64_t y, uint64_t seed) { return double(lattice_bits(x, y, seed)) * 0x1.0p-53; }

// Noise coordinates are clamped to this magnitude, within which the kernels' floor is exact.
constexpr double kMaxCoordinate = 0x1.0p50;

// Queries of smooth value noise in [0, 1): out[k] is the noise at (x[k], y[k]) of seed[k],
// bilinear between the lattice() values at the corners of its cell, smoothed by s^2 (3 - 2 s).
// With period[k] > 0 it wraps x (seamless around a cylinder) and needs 0 <= x[k] < period[k].
struct Queries {
  const double* x;
  const double* y;
  const uint64_t* seed;
  const int64_t* period;
};

struct Kernels {
  void (*value_noise)(long count, const Queries& queries, double* out);
  // out[k]: the direction (dx[k], dy[k]) from a trunk's axis as a fraction of a turn, in [0, 1),
  // by an atan2 good to about 1e-5 rad (a polynomial: texture coordinates only).
  void (*turns)(long count, const double* dy, const double* dx, double* out);
  // out[k]: channels[k], clamped to [0, 1], as a byte (times 255, rounded half up).
  void (*to_bytes)(long count, const double* channels, uint8_t* out);
};

extern const Kernels kernels_baseline, kernels_avx2, kernels_avx512;
// The build's table (defined with the camera, which the builds' files are not).
const Kernels& kernels_of(cpu_build::Build build);

}  // namespace mpcde::sim::texture
