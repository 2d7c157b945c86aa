// The exploring mode's yaw lattice (paper Sec. IV-A): n layers t_psi apart of m candidate yaws,
// edges only between consecutive layers within the yaw-rate limit (wrapping at +-pi), solved
// exactly for the path of largest total reward. The lattice is a layered DAG, so a dynamic
// programme layer by layer is exact whatever the rewards' signs; Dijkstra on Eq. 5's costs -R,
// all <= 0, is not (paper reading R9).
#pragma once

#include <functional>
#include <vector>

namespace mpcde::yaw_planner {

struct YawLattice {
  double start_yaw = 0;       // rad, layer 0's only node: the yaw commanded now
  int layers = 12;            // n: layers after the start
  int candidates = 64;        // m: yaws per layer, start_yaw + j 2 pi / m, so holding is a path
  double max_step_rad = 0.2;  // the largest turn between layers: yaw_rate_max * t_psi

  double spacing() const;
  double yaw(int candidate) const;  // rad, in (-pi, pi]
  // The offsets (candidate index differences modulo m, each once, in [-m/2, m/2]) of the edges:
  // those whose turn, the short way round, is at most max_step_rad.
  std::vector<int> step_offsets() const;
};

// The reward of the edge into candidate TO of layer LAYER (1..n) from candidate FROM of layer
// LAYER - 1; layer 0 holds candidate 0 only.
using EdgeReward = std::function<double(int layer, int from, int to)>;

struct LatticePath {
  std::vector<int> candidates;  // one per layer 1..n
  double reward = 0;            // the sum of its edges' rewards
};

// The path of largest reward; ties go to the first found. Throws std::invalid_argument on a
// lattice without layers or candidates.
LatticePath best_path(const YawLattice& lattice, const EdgeReward& reward);

}  // namespace mpcde::yaw_planner
