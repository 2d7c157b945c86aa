#include "mpcde/yaw_planner/yaw_lattice.hpp"

#include "mpcde/yaw_planner/yaw_math.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace mpcde::yaw_planner;

namespace {

// Random rewards of both signs per (layer, from, to).
struct RandomRewards {
  RandomRewards(const YawLattice& l, unsigned seed) : m(l.candidates) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    table.resize(std::size_t(l.layers + 1) * m * m);
    for (double& r : table) r = u(rng);
  }
  double operator()(int layer, int from, int to) const {
    return table[(std::size_t(layer) * m + from) * m + to];
  }
  int m;
  std::vector<double> table;
};

bool feasible_turn(const YawLattice& l, int from, int to) {
  return std::abs(yaw_difference(l.yaw(to), l.yaw(from))) <= l.max_step_rad + 1e-9;
}

// Every sequence of candidates, its turns checked on the yaws themselves.
double brute_force_best(const YawLattice& l, const EdgeReward& reward) {
  double best = -INFINITY;
  std::vector<int> path(l.layers, 0);
  const long total = std::lround(std::pow(l.candidates, l.layers));
  for (long code = 0; code < total; ++code) {
    long c = code;
    for (int i = 0; i < l.layers; ++i, c /= l.candidates) path[i] = int(c % l.candidates);
    double sum = 0;
    bool ok = true;
    for (int i = 0; i < l.layers && ok; ++i) {
      const int from = i == 0 ? 0 : path[i - 1];
      ok = feasible_turn(l, from, path[i]);
      sum += reward(i + 1, from, path[i]);
    }
    if (ok) best = std::max(best, sum);
  }
  return best;
}

double reward_of(const YawLattice& l, const EdgeReward& reward, const LatticePath& p) {
  double sum = 0;
  for (int i = 0; i < l.layers; ++i) {
    const int from = i == 0 ? 0 : p.candidates[i - 1];
    EXPECT_TRUE(feasible_turn(l, from, p.candidates[i]));
    sum += reward(i + 1, from, p.candidates[i]);
  }
  return sum;
}

}  // namespace

TEST(YawLattice, DefaultLatticeTurnsTwoCandidatesPerStep) {
  const YawLattice l{0.3, 12, 64, 2.0 * 0.1};
  EXPECT_EQ(l.step_offsets(), (std::vector<int>{-2, -1, 0, 1, 2}));
  EXPECT_NEAR(l.yaw(0), 0.3, 1e-12);
  EXPECT_NEAR(l.spacing(), 2 * M_PI / 64, 1e-12);
}

TEST(YawLattice, OffsetsWrapAndAppearOnce) {
  EXPECT_EQ((YawLattice{0, 1, 8, 10.0}.step_offsets().size()), 8u);
  EXPECT_EQ((YawLattice{0, 1, 8, 0.1}.step_offsets()), std::vector<int>{0});
  EXPECT_EQ((YawLattice{0, 1, 1, 0.1}.step_offsets()), std::vector<int>{0});
}

TEST(YawLattice, DynamicProgrammeEqualsBruteForce) {
  // n = 4, m = 8, across +-pi, with turns of one, two or all candidates a step; rewards of both
  // signs (all negative in the last case: Eq. 5's costs would all be positive there).
  for (double start : {0.0, M_PI - 0.1, -M_PI + 0.05, 2.0}) {
    for (double max_step : {0.8, 1.6, 4.0}) {
      for (unsigned seed = 0; seed < 5; ++seed) {
        const YawLattice l{start, 4, 8, max_step};
        const RandomRewards table(l, seed);
        EdgeReward reward = table;
        if (seed == 4) reward = [&](int i, int f, int t) { return table(i, f, t) - 2; };
        const LatticePath p = best_path(l, reward);
        ASSERT_EQ(p.candidates.size(), 4u);
        EXPECT_NEAR(p.reward, brute_force_best(l, reward), 1e-12)
            << "start " << start << " step " << max_step << " seed " << seed;
        EXPECT_NEAR(p.reward, reward_of(l, reward, p), 1e-12);
      }
    }
  }
}

TEST(YawLattice, EveryTurnOfTheBestPathIsWithinTheRateLimit) {
  // Rewards pull the camera to the far side through +-pi as fast as it may go.
  const YawLattice l{M_PI - 0.05, 12, 64, 0.2};
  const LatticePath p = best_path(
      l, [&](int, int, int to) { return -std::abs(yaw_difference(l.yaw(to), -M_PI / 2)); });
  double previous = l.yaw(0);
  for (int j : p.candidates) {
    EXPECT_LE(std::abs(yaw_difference(l.yaw(j), previous)), 0.2 + 1e-12);
    previous = l.yaw(j);
  }
  // It got there (1.62 rad the short way, across +pi; 4.66 rad back through 0 is out of reach).
  EXPECT_LT(std::abs(yaw_difference(previous, -M_PI / 2)), l.spacing());
}

TEST(YawLattice, RejectsAnEmptyLattice) {
  EXPECT_THROW(best_path(YawLattice{0, 0, 8, 0.2}, [](int, int, int) { return 0.0; }),
               std::invalid_argument);
}
