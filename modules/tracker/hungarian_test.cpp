#include "mpcde/tracker/hungarian.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

using mpcde::tracker::kForbidden;
using mpcde::tracker::solve_assignment;

namespace {

struct Quality {
  int pairs = 0;
  double cost = 0;
};

// Every assignment is a permutation of the padded square matrix with its padding and forbidden
// pairs dropped: try them all, keep the most pairs, then the least cost.
Quality exhaustive_best(const Eigen::MatrixXd& cost) {
  const int n = int(std::max(cost.rows(), cost.cols()));
  std::vector<int> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  Quality best{-1, 0};
  do {
    Quality q;
    for (int r = 0; r < cost.rows(); ++r) {
      if (perm[r] < cost.cols() && cost(r, perm[r]) != kForbidden) {
        ++q.pairs;
        q.cost += cost(r, perm[r]);
      }
    }
    if (q.pairs > best.pairs || (q.pairs == best.pairs && q.cost < best.cost)) best = q;
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

Quality quality_of(const Eigen::MatrixXd& cost, const std::vector<int>& assignment) {
  Quality q;
  std::vector<bool> column_used(cost.cols(), false);
  for (int r = 0; r < cost.rows(); ++r) {
    const int c = assignment[r];
    if (c < 0) continue;
    EXPECT_LT(c, cost.cols());
    EXPECT_FALSE(column_used[c]) << "column " << c << " assigned twice";
    EXPECT_NE(cost(r, c), kForbidden) << "forbidden pair (" << r << ", " << c << ") assigned";
    column_used[c] = true;
    ++q.pairs;
    q.cost += cost(r, c);
  }
  return q;
}

}  // namespace

TEST(Hungarian, EqualsExhaustiveSearchOnRandomMatricesWithForbiddenPairs) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> size(1, 7);
  std::uniform_real_distribution<double> value(0, 10);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 600; ++trial) {
    const int rows = size(rng);
    const int cols = trial % 3 == 0 ? rows : size(rng);  // a third square, the rest rectangular
    const double forbidden_share = (trial % 4) * 0.25;   // 0 % to 75 % gated out
    Eigen::MatrixXd cost(rows, cols);
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        // Integer costs in a third of the cases, to force ties.
        const double v = trial % 3 == 1 ? std::floor(value(rng)) : value(rng);
        cost(r, c) = unit(rng) < forbidden_share ? kForbidden : v;
      }
    }
    const std::vector<int> assignment = solve_assignment(cost);
    ASSERT_EQ(int(assignment.size()), rows);
    const Quality got = quality_of(cost, assignment);
    const Quality want = exhaustive_best(cost);
    ASSERT_EQ(got.pairs, want.pairs) << "trial " << trial << "\n" << cost;
    ASSERT_NEAR(got.cost, want.cost, 1e-9) << "trial " << trial << "\n" << cost;
  }
}

TEST(Hungarian, MatchesAsManyAsPossibleBeforeMinimisingCost) {
  // Row 0 alone would take column 0 (cost 1); that leaves row 1 unmatched, so two pairs at a
  // total of 10 win.
  Eigen::MatrixXd cost(2, 2);
  cost << 1, 4, 6, kForbidden;
  EXPECT_EQ(solve_assignment(cost), (std::vector<int>{1, 0}));
}

TEST(Hungarian, HandlesEmptyAllForbiddenAndNegativeCosts) {
  EXPECT_TRUE(solve_assignment(Eigen::MatrixXd(0, 3)).empty());
  EXPECT_EQ(solve_assignment(Eigen::MatrixXd(2, 0)), (std::vector<int>{-1, -1}));
  EXPECT_EQ(solve_assignment(Eigen::MatrixXd::Constant(2, 3, kForbidden)),
            (std::vector<int>{-1, -1}));
  Eigen::MatrixXd cost(3, 2);
  cost << -5, -1, -2, -3, 0, kForbidden;
  EXPECT_EQ(solve_assignment(cost), (std::vector<int>{0, 1, -1}));
}

TEST(Hungarian, RejectsNaNAndMinusInfinity) {
  Eigen::MatrixXd cost = Eigen::MatrixXd::Ones(2, 2);
  cost(1, 0) = std::nan("");
  EXPECT_THROW(solve_assignment(cost), std::invalid_argument);
  cost(1, 0) = -kForbidden;
  EXPECT_THROW(solve_assignment(cost), std::invalid_argument);
}
