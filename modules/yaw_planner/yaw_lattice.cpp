#include "mpcde/yaw_planner/yaw_lattice.hpp"

#include "mpcde/yaw_planner/yaw_math.hpp"

#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace mpcde::yaw_planner {
namespace {

// Turns this much over the limit are rounding, not violations.
constexpr double kTurnTolerance = 1e-9;

}  // namespace

double YawLattice::spacing() const { return 2 * M_PI / candidates; }

double YawLattice::yaw(int candidate) const { return wrap_angle(start_yaw + candidate * spacing()); }

std::vector<int> YawLattice::step_offsets() const {
  std::vector<int> offsets;
  // -m/2 and m/2 are the same candidate: the range holds each residue once.
  for (int d = -((candidates - 1) / 2); d <= candidates / 2; ++d) {
    if (std::abs(d) * spacing() <= max_step_rad + kTurnTolerance) offsets.push_back(d);
  }
  return offsets;
}

LatticePath best_path(const YawLattice& lattice, const EdgeReward& reward) {
  if (lattice.layers < 1 || lattice.candidates < 1) {
    throw std::invalid_argument("yaw lattice: needs at least one layer and one candidate");
  }
  const int m = lattice.candidates;
  const std::vector<int> offsets = lattice.step_offsets();
  constexpr double kUnreachable = -std::numeric_limits<double>::infinity();
  // best[j]: the largest reward of a path from the start to candidate j of the current layer.
  std::vector<double> best(m, kUnreachable), next(m);
  best[0] = 0;
  std::vector<std::vector<int>> parent(lattice.layers + 1, std::vector<int>(m, -1));
  for (int layer = 1; layer <= lattice.layers; ++layer) {
    std::fill(next.begin(), next.end(), kUnreachable);
    for (int from = 0; from < m; ++from) {
      if (best[from] == kUnreachable) continue;
      for (int d : offsets) {
        const int to = ((from + d) % m + m) % m;
        const double value = best[from] + reward(layer, from, to);
        if (value > next[to]) {
          next[to] = value;
          parent[layer][to] = from;
        }
      }
    }
    best.swap(next);
  }
  int end = 0;
  for (int j = 1; j < m; ++j) {
    if (best[j] > best[end]) end = j;
  }
  LatticePath path;
  path.reward = best[end];
  path.candidates.resize(lattice.layers);
  for (int layer = lattice.layers, j = end; layer >= 1; --layer) {
    path.candidates[layer - 1] = j;
    j = parent[layer][j];
  }
  return path;
}

}  // namespace mpcde::yaw_planner
