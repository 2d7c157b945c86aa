// Optimal assignment (Hungarian algorithm, Kuhn-Munkres with potentials, O(n^2 m)) for
// rectangular cost matrices with forbidden pairs: the data association of the tracker.
#pragma once

#include <Eigen/Core>

#include <limits>
#include <vector>

namespace mpcde::tracker {

// Marks a pair that must not be assigned (e.g. outside the gate).
inline constexpr double kForbidden = std::numeric_limits<double>::infinity();

// For COST (rows x cols, finite or kForbidden), the column assigned to each row, or -1. Each
// column serves at most one row. Among the assignments of allowed pairs it returns one with the
// most pairs and, among those, the least total cost: a gated-out pair never displaces a match.
// Throws std::invalid_argument on NaN or -inf entries.
std::vector<int> solve_assignment(const Eigen::MatrixXd& cost);

}  // namespace mpcde::tracker
