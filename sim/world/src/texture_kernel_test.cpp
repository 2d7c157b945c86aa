#include "texture_kernel.hpp"

#include "mpcde/cpu_build/cpu_build.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace mpcde::sim::texture {
namespace {

// Value noise as its definition reads, one query at a time: the cell by std::floor, the
// corners' lattice values, the smoothed bilinear blend.
double reference_noise(double x, double y, uint64_t seed, int64_t period) {
  const double fx = std::floor(x), fy = std::floor(y);
  const int64_t x0 = int64_t(fx), y0 = int64_t(fy);
  const int64_t x1 = x0 + 1 == period ? 0 : x0 + 1;
  auto smooth = [](double s) { return s * s * (3 - 2 * s); };
  const double sx = smooth(x - fx), sy = smooth(y - fy);
  const double a = lattice(x0, y0, seed), b = lattice(x1, y0, seed);
  const double c = lattice(x0, y0 + 1, seed), d = lattice(x1, y0 + 1, seed);
  const double bottom = a + sx * (b - a), top = c + sx * (d - c);
  return bottom + sy * (top - bottom);
}

// Coordinates the camera asks (metres times a scale, both signs), and the awkward ones: whole
// numbers and their neighbours, halves, and the last cells of a period.
struct Asked {
  std::vector<double> x, y;
  std::vector<uint64_t> seed;
  std::vector<int64_t> period;
};

Asked asked_queries() {
  Asked q;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> metres(-60, 60);
  auto ask = [&](double x, double y, int64_t period) {
    q.x.push_back(x), q.y.push_back(y), q.seed.push_back(rng()), q.period.push_back(period);
  };
  for (int k = 0; k < 2000; ++k) ask(25 * metres(rng), 2.5 * metres(rng), 0);
  for (double whole : {-1e6, -3.0, -1.0, 0.0, 1.0, 2.0, 1e6, 0x1.0p40}) {
    for (double x : {whole, std::nextafter(whole, -1e300), std::nextafter(whole, 1e300), whole + 0.5}) ask(x, -x, 0);
  }
  for (int64_t period : {3, 7, 40}) {
    std::uniform_real_distribution<double> around(0, double(period));
    for (int k = 0; k < 200; ++k) ask(around(rng), metres(rng), period);
    ask(std::nextafter(double(period), 0), 1.25, period);
    ask(double(period - 1), 1.25, period);
  }
  return q;
}

TEST(TextureKernel, EveryBuildIsTheDefinitionToTheBit) {
  const Asked q = asked_queries();
  const long n = long(q.x.size());
  for (cpu_build::Build build : cpu_build::builds_here()) {
    std::vector<double> out(std::size_t(n), -1);
    kernels_of(build).value_noise(n, {q.x.data(), q.y.data(), q.seed.data(), q.period.data()}, out.data());
    for (long k = 0; k < n; ++k) {
      const double want = reference_noise(q.x[k], q.y[k], q.seed[k], q.period[k]);
      ASSERT_EQ(std::memcmp(&out[k], &want, sizeof want), 0)
          << cpu_build::build_name(build) << ": query " << k << " at (" << q.x[k] << ", " << q.y[k] << "), period "
          << q.period[k] << ": " << out[k] << " against " << want;
      ASSERT_GE(out[k], 0);
      ASSERT_LT(out[k], 1);
    }
  }
}

// A run of queries of every length up to a few vectors leaves every tail of the builds' loops.
TEST(TextureKernel, EveryLengthOfRunGivesTheSameValues) {
  const Asked q = asked_queries();
  std::vector<double> whole(q.x.size());
  kernels_baseline.value_noise(long(q.x.size()), {q.x.data(), q.y.data(), q.seed.data(), q.period.data()},
                               whole.data());
  for (cpu_build::Build build : cpu_build::builds_here()) {
    for (long length = 0; length <= 40; ++length) {
      std::vector<double> part(std::size_t(length) + 1, -7);
      kernels_of(build).value_noise(length, {q.x.data() + 3, q.y.data() + 3, q.seed.data() + 3, q.period.data() + 3},
                                    part.data());
      for (long k = 0; k < length; ++k) ASSERT_EQ(part[k], whole[3 + k]) << cpu_build::build_name(build) << ", " << length;
      ASSERT_EQ(part[length], -7) << "wrote past the run";
    }
  }
}

// Every direction around a trunk, the axes' and the diagonals' among them, and offsets from a
// millimetre to a hundred metres: within 1e-5 rad of std::atan2 as a fraction of a turn in
// [0, 1), and the same bits in every build.
TEST(TextureKernel, TurnsAreAtan2sFractionOfATurnInEveryBuild) {
  std::vector<double> dy, dx;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), size(-3, 2);
  for (int k = 0; k < 3000; ++k) {
    const double a = angle(rng), r = std::pow(10.0, size(rng));
    dy.push_back(r * std::sin(a)), dx.push_back(r * std::cos(a));
  }
  for (double a = -M_PI; a <= M_PI; a += M_PI / 4) dy.push_back(0.3 * std::sin(a)), dx.push_back(0.3 * std::cos(a));
  for (double x : {1.0, -1.0, 0.0}) dy.push_back(-1e-17), dx.push_back(x);
  const long n = long(dy.size());
  std::vector<double> baseline(static_cast<std::size_t>(n));
  kernels_baseline.turns(n, dy.data(), dx.data(), baseline.data());
  for (long k = 0; k < n; ++k) {
    ASSERT_GE(baseline[k], 0) << k;
    ASSERT_LT(baseline[k], 1) << k;
    double want = std::atan2(dy[k], dx[k]) / (2 * M_PI);
    if (want < 0) want += 1;
    const double apart = std::min(std::abs(baseline[k] - want), 1 - std::abs(baseline[k] - want));  // around the turn
    ASSERT_LT(apart * 2 * M_PI, 1e-5) << "(" << dx[k] << ", " << dy[k] << ")";
  }
  for (cpu_build::Build build : cpu_build::builds_here()) {
    std::vector<double> out(static_cast<std::size_t>(n));
    kernels_of(build).turns(n, dy.data(), dx.data(), out.data());
    ASSERT_EQ(std::memcmp(out.data(), baseline.data(), out.size() * sizeof(double)), 0) << cpu_build::build_name(build);
  }
}

// A channel's byte is round(255 c) with c clamped to [0, 1], halves up; the builds agree on
// every value, the halves and what lies next to them among them.
TEST(TextureKernel, BytesAreTheChannelsRoundedInEveryBuild) {
  std::vector<double> channels = {-1, 0, 1, 2, 0.5, 1.0 / 255, 254.5 / 255};
  for (int b = 0; b < 256; ++b) {
    for (double c : {(b + 0.5) / 255, std::nextafter((b + 0.5) / 255, 0.0), b / 255.0}) channels.push_back(c);
  }
  const long n = long(channels.size());
  std::vector<uint8_t> baseline(static_cast<std::size_t>(n));
  kernels_baseline.to_bytes(n, channels.data(), baseline.data());
  const std::vector<uint8_t> known = {0, 0, 255, 255, 128, 1, 255};
  EXPECT_EQ(std::vector<uint8_t>(baseline.begin(), baseline.begin() + 7), known);
  for (long k = 7; k < n; ++k) {
    ASSERT_NEAR(double(baseline[k]), 255 * channels[k], 0.5 + 1e-9) << channels[k];
  }
  for (cpu_build::Build build : cpu_build::builds_here()) {
    std::vector<uint8_t> out(static_cast<std::size_t>(n));
    kernels_of(build).to_bytes(n, channels.data(), out.data());
    EXPECT_EQ(out, baseline) << cpu_build::build_name(build);
  }
}

}  // namespace
}  // namespace mpcde::sim::texture
