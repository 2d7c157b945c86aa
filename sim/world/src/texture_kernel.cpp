// Compiled once per build (mpcde/cpu_build): MPCDE_CPU_BUILD names its Kernels. The loops have
// no branches, calls or conversions between 64-bit integers and doubles (instructions that
// AVX2 lacks), so that they vectorise at the build's width; each such conversion is done by
// exact bit arithmetic instead.
#include "texture_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#define MPCDE_TEXTURE_NAME(build) MPCDE_TEXTURE_PASTE(kernels_, build)
#define MPCDE_TEXTURE_PASTE(a, b) a##b

namespace mpcde::sim::texture {
namespace {

int64_t bits_of(double x) {
  int64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

double double_of(int64_t b) {
  double x;
  std::memcpy(&x, &b, sizeof x);
  return x;
}

// 1.5 * 2^52: adding it to |x| < 2^51 rounds x to an integer, which its low bits then hold.
constexpr double kRound = 0x1.8p52;

// floor(x) as a double and as an integer, for |x| <= kMaxCoordinate.
void floor_of(double x, double& floored, int64_t& integer) {
  const double shifted = x + kRound;
  const double nearest = shifted - kRound;
  const bool above = nearest > x;
  floored = nearest - (above ? 1.0 : 0.0);
  integer = (bits_of(shifted) - bits_of(kRound)) - (above ? 1 : 0);
}

// double(v) for v < 2^53: its upper 52 bits by 2^52's exponent, then its last bit.
double exact_double(uint64_t v) {
  const double half = double_of(int64_t((v >> 1) | uint64_t(bits_of(0x1.0p52)))) - 0x1.0p52;
  return 2 * half + ((v & 1) ? 1.0 : 0.0);
}

double corner(int64_t x, int64_t y, uint64_t seed) { return exact_double(lattice_bits(x, y, seed)) * 0x1.0p-53; }

void value_noise(long count, const Queries& q, double* __restrict out) {
  const double* __restrict xs = q.x;
  const double* __restrict ys = q.y;
  const uint64_t* __restrict seeds = q.seed;
  const int64_t* __restrict periods = q.period;
  for (long k = 0; k < count; ++k) {
    // std::clamp, which GCC vectorises where it does not the same selects written out.
    const double x = std::clamp(xs[k], -kMaxCoordinate, kMaxCoordinate);
    const double y = std::clamp(ys[k], -kMaxCoordinate, kMaxCoordinate);
    double fx, fy;
    int64_t x0, y0;
    floor_of(x, fx, x0);
    floor_of(y, fy, y0);
    const int64_t x1 = x0 + 1 == periods[k] ? 0 : x0 + 1, y1 = y0 + 1;
    const uint64_t seed = seeds[k];
    const double a = corner(x0, y0, seed), b = corner(x1, y0, seed);
    const double c = corner(x0, y1, seed), d = corner(x1, y1, seed);
    const double sx0 = x - fx, sy0 = y - fy;
    const double sx = sx0 * sx0 * (3 - 2 * sx0), sy = sy0 * sy0 * (3 - 2 * sy0);
    const double bottom = a + sx * (b - a), top = c + sx * (d - c);
    out[k] = bottom + sy * (top - bottom);
  }
}

// atan2 by a polynomial in min / max of the arguments' sizes, selects rather than branches.
double fast_atan2(double y, double x) {
  const double ax = std::abs(x), ay = std::abs(y);
  const double z = std::min(ax, ay) / std::max(std::max(ax, ay), 1e-300);
  const double z2 = z * z;
  double a = z * (0.99997726 + z2 * (-0.33262347 + z2 * (0.19354346 + z2 * (-0.11643287 + z2 * (0.05265332 + z2 * -0.01172120)))));
  a = ay > ax ? M_PI / 2 - a : a;
  a = x < 0 ? M_PI - a : a;
  return y < 0 ? -a : a;
}

void turns(long count, const double* __restrict dy, const double* __restrict dx, double* __restrict out) {
  for (long k = 0; k < count; ++k) {
    double turn = fast_atan2(dy[k], dx[k]) / (2 * M_PI);
    turn = turn < 0 ? turn + 1 : turn;
    out[k] = turn >= 1 ? 0 : turn;  // -1e-17 + 1 rounds to 1
  }
}

void to_bytes(long count, const double* __restrict channels, uint8_t* __restrict out) {
  for (long k = 0; k < count; ++k) out[k] = uint8_t(std::clamp(channels[k], 0.0, 1.0) * 255 + 0.5);
}

}  // namespace

const Kernels MPCDE_TEXTURE_NAME(MPCDE_CPU_BUILD) = {value_noise, turns, to_bytes};

}  // namespace mpcde::sim::texture
