// For baseline_libm_test: prints, per function of libm that glibc builds more than once, a hash
// of its results' bits over many arguments. `--as-started` skips use_baseline_libm().
#include "mpcde/cpu_build/baseline_libm.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <random>
#include <utility>

namespace {

// FNV-1a over the bits of f(x, y) for a fixed sequence of arguments in [lo, hi) (mt19937_64's
// draws, the same on every machine).
template <class T, class F>
uint64_t hash_of(F f, double lo, double hi) {
  std::mt19937_64 rng(1);
  auto uniform = [&] { return lo + (hi - lo) * (double(rng() >> 11) * 0x1.0p-53); };
  uint64_t hash = 0xcbf29ce484222325ull;
  for (int k = 0; k < 200000; ++k) {
    const T x = T(uniform()), y = T(uniform());
    const T r = f(x, y);
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &r, sizeof r);
    for (unsigned char b : bytes) hash = (hash ^ b) * 0x100000001b3ull;
  }
  return hash;
}

}  // namespace

int main(int argc, char** argv) {
  if (!(argc == 2 && std::strcmp(argv[1], "--as-started") == 0)) mpcde::cpu_build::use_baseline_libm(argv);
  const std::pair<const char*, uint64_t> rows[] = {
      {"exp", hash_of<double>([](double x, double) { return std::exp(x); }, -30, 30)},
      {"log", hash_of<double>([](double x, double) { return std::log(x); }, 1e-6, 1e3)},
      {"log2", hash_of<double>([](double x, double) { return std::log2(x); }, 1e-6, 1e3)},
      {"pow", hash_of<double>([](double x, double y) { return std::pow(x, y); }, 0, 8)},
      {"sin", hash_of<double>([](double x, double) { return std::sin(x); }, -100, 100)},
      {"cos", hash_of<double>([](double x, double) { return std::cos(x); }, -100, 100)},
      {"tan", hash_of<double>([](double x, double) { return std::tan(x); }, -10, 10)},
      {"atan", hash_of<double>([](double x, double) { return std::atan(x); }, -10, 10)},
      {"atan2", hash_of<double>([](double x, double y) { return std::atan2(y, x); }, -10, 10)},
      {"asin", hash_of<double>([](double x, double) { return std::asin(x); }, -1, 1)},
      {"acos", hash_of<double>([](double x, double) { return std::acos(x); }, -1, 1)},
      // A sine and a cosine of one argument: GCC calls sincos.
      {"sincos", hash_of<double>([](double x, double) { return std::sin(x) + 3 * std::cos(x); }, -100, 100)},
      {"expf", hash_of<float>([](float x, float) { return std::exp(x); }, -30, 30)},
      {"logf", hash_of<float>([](float x, float) { return std::log(x); }, 1e-6, 1e3)},
      {"powf", hash_of<float>([](float x, float y) { return std::pow(x, y); }, 0, 8)},
      {"sinf", hash_of<float>([](float x, float) { return std::sin(x); }, -100, 100)},
      {"cosf", hash_of<float>([](float x, float) { return std::cos(x); }, -100, 100)},
  };
  for (const auto& [name, hash] : rows) std::printf("%-6s %016llx\n", name, static_cast<unsigned long long>(hash));
  return 0;
}
