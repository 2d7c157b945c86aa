#include "mpcde/cpu_build/cpu_build.hpp"

#include <cstdlib>
#include <stdexcept>

namespace mpcde::cpu_build {
namespace {

struct Row {
  Build build;
  const char* name;
};

// Slowest first.
constexpr Row kRows[] = {
    {Build::kBaseline, "baseline"}, {Build::kAvx2, "avx2"}, {Build::kAvx512, "avx512"}};

const Row& row_of(Build build) {
  for (const Row& row : kRows) {
    if (row.build == build) return row;
  }
  throw std::invalid_argument("unknown CPU build");
}

}  // namespace

bool runs_here(Build build) {
  __builtin_cpu_init();
  // __builtin_cpu_supports takes only literals.
  switch (build) {
    case Build::kBaseline: return true;
    case Build::kAvx2: return __builtin_cpu_supports("avx2");
    case Build::kAvx512: return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  }
  return false;
}

std::vector<Build> builds_here() {
  std::vector<Build> builds;
  for (const Row& row : kRows) {
    if (runs_here(row.build)) builds.push_back(row.build);
  }
  return builds;
}

std::string build_name(Build build) { return row_of(build).name; }

Build chosen_build() {
  const std::vector<Build> here = builds_here();
  const char* forced = std::getenv("MPCDE_KERNELS");
  if (!forced || !*forced) return here.back();
  std::string names;
  for (Build b : here) {
    if (build_name(b) == forced) return b;
    names += (names.empty() ? "" : ", ") + build_name(b);
  }
  throw std::runtime_error(std::string("MPCDE_KERNELS=") + forced +
                           ": not a kernel build this CPU runs (" + names + ")");
}

}  // namespace mpcde::cpu_build
