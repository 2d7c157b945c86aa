#include "mpcde/tracker/hungarian.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mpcde::tracker {
namespace {

// Minimum-cost perfect assignment of every row of A (rows <= cols, all finite) to distinct
// columns: the shortest-augmenting-path form with row and column potentials (1-based inside).
std::vector<int> assign_rows(const Eigen::MatrixXd& a) {
  const int n = int(a.rows()), m = int(a.cols());
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> row_of_col(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    row_of_col[0] = i;
    int j0 = 0;
    std::vector<double> min_reduced(m + 1, inf);
    std::vector<bool> used(m + 1, false);
    do {
      used[j0] = true;
      const int i0 = row_of_col[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double reduced = a(i0 - 1, j - 1) - u[i0] - v[j];
        if (reduced < min_reduced[j]) {
          min_reduced[j] = reduced;
          way[j] = j0;
        }
        if (min_reduced[j] < delta) {
          delta = min_reduced[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[row_of_col[j]] += delta;
          v[j] -= delta;
        } else {
          min_reduced[j] -= delta;
        }
      }
      j0 = j1;
    } while (row_of_col[j0] != 0);
    do {  // flip the augmenting path
      const int j1 = way[j0];
      row_of_col[j0] = row_of_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> col_of_row(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (row_of_col[j] != 0) col_of_row[row_of_col[j] - 1] = j - 1;
  }
  return col_of_row;
}

}  // namespace

std::vector<int> solve_assignment(const Eigen::MatrixXd& cost) {
  double lowest = std::numeric_limits<double>::infinity();
  double highest = -lowest;
  for (Eigen::Index i = 0; i < cost.size(); ++i) {
    const double c = cost.data()[i];
    if (std::isnan(c) || c == -kForbidden) {
      throw std::invalid_argument("solve_assignment: NaN or -inf cost");
    }
    if (c == kForbidden) continue;
    lowest = std::min(lowest, c);
    highest = std::max(highest, c);
  }
  std::vector<int> result(cost.rows(), -1);
  if (highest < lowest) return result;  // empty, or every pair forbidden

  // Shift the allowed costs to [0, span] and give forbidden pairs a cost above any total of
  // min(rows, cols) allowed ones: then fewer forbidden pairs always wins, and forbidden pairs
  // left in the optimum are dropped afterwards.
  const bool transpose = cost.rows() > cost.cols();
  const Eigen::MatrixXd oriented = transpose ? Eigen::MatrixXd(cost.transpose()) : cost;
  const double span = highest - lowest;
  const double forbidden_cost = double(oriented.rows() + 1) * (span + 1.0);
  const Eigen::MatrixXd shifted =
      oriented.unaryExpr([&](double c) { return c == kForbidden ? forbidden_cost : c - lowest; });

  const std::vector<int> assigned = assign_rows(shifted);
  for (int r = 0; r < int(assigned.size()); ++r) {
    const int c = assigned[r];
    if (oriented(r, c) == kForbidden) continue;
    if (transpose) {
      result[c] = r;
    } else {
      result[r] = c;
    }
  }
  return result;
}

}  // namespace mpcde::tracker
