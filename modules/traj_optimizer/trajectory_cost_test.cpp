#include "mpcde/traj_optimizer/test_support.hpp"
#include "mpcde/traj_optimizer/trajectory_cost.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace mpcde::traj_optimizer;
using mpcde::traj_optimizer::test_support::PillarField;

// The full cost of Eq. 15 (energy, time, speed, acceleration, obstacle, swarm) and the comfort
// term against central differences, on random problems chosen so that every penalty is active.
TEST(TrajectoryCost, GradientMatchesFiniteDifferencesOnRandomProblems) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1, 1);
  for (int trial = 0; trial < 12; ++trial) {
    const int pieces = 2 + trial % 5;
    BoundaryState head, tail;
    head.position = Eigen::Vector3d(0, 0, 1);
    head.velocity = Eigen::Vector3d(1.0 + 0.3 * unit(rng), 0.2 * unit(rng), 0);
    tail.position = Eigen::Vector3d(6, 0.5 * unit(rng), 1);
    Eigen::Matrix3Xd q(3, pieces - 1);
    Eigen::VectorXd durations(pieces);
    for (int k = 0; k < pieces; ++k) {
      durations(k) = (6.0 / pieces) * (0.5 + 0.3 * (unit(rng) + 1));  // fast: limits are exceeded
      if (k + 1 < pieces) {
        q.col(k) = head.position + (tail.position - head.position) * double(k + 1) / pieces +
                   0.3 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
      }
    }
    // One pillar across the straight line (a single smooth distance), two neighbours crossing.
    const PillarField field(test_support::make_window({-1, -4, 0}, {8, 4, 3}, 0.1),
                            {{Eigen::Vector2d(3 + unit(rng), 0.5 * unit(rng)), 0.3}});
    std::vector<PredictedNeighbour> neighbours = {
        PredictedNeighbour::constant_velocity({2, -2, 1.2}, {0.3, 1.0, 0}, -0.1, 100, 0.7),
        PredictedNeighbour::constant_velocity({5, 2, 0.8}, {-0.5, -1.0, 0.1}, 0.0, 100, 0.84)};
    CostParams params;
    params.max_velocity = 1.0;
    params.max_acceleration = 1.0;
    params.comfort_distance = 1.5;
    TrajectoryCost cost(head, tail, pieces, field, neighbours, params);
    Eigen::VectorXd x = cost.pack(q, durations);
    Eigen::VectorXd gradient(cost.num_variables());
    cost.evaluate(x.data(), gradient.data());
    const CostBreakdown& terms = cost.breakdown();
    EXPECT_GT(terms.obstacle, 0) << trial;
    EXPECT_GT(terms.swarm, 0) << trial;
    EXPECT_GT(terms.comfort, 0) << trial;
    EXPECT_GT(terms.velocity + terms.acceleration, 0) << trial;

    Eigen::VectorXd numeric(cost.num_variables());
    for (int i = 0; i < x.size(); ++i) {
      const double h = 1e-5 * std::max(1.0, std::abs(x(i)));
      Eigen::VectorXd plus = x, minus = x;
      plus(i) += h;
      minus(i) -= h;
      numeric(i) = (cost.evaluate(plus.data(), nullptr) - cost.evaluate(minus.data(), nullptr)) / (2 * h);
    }
    const double error = (numeric - gradient).lpNorm<Eigen::Infinity>() / gradient.lpNorm<Eigen::Infinity>();
    EXPECT_LT(error, 1e-6) << "trial " << trial << "\nanalytic " << gradient.transpose()
                           << "\nnumeric  " << numeric.transpose();
  }
}

TEST(TrajectoryCost, EnergyTermOfARestToRestPieceIs720) {
  const PillarField empty(test_support::make_window({-1, -1, -1}, {2, 1, 1}, 0.1), {});
  BoundaryState head, tail;
  tail.position = Eigen::Vector3d(1, 0, 0);
  CostParams params;
  params.weights.time = 0;
  params.max_velocity = params.max_acceleration = 100;
  TrajectoryCost cost(head, tail, 1, empty, {}, params);
  const Eigen::VectorXd x = cost.pack(Eigen::Matrix3Xd(3, 0), Eigen::VectorXd::Ones(1));
  EXPECT_NEAR(cost.evaluate(x.data(), nullptr), 720.0, 1e-9);
}

TEST(TrajectoryCost, TheComfortTermActsOnNeighboursBesideAndBehindNotAhead) {
  const PillarField empty(test_support::make_window({-1, -4, 0}, {8, 4, 3}, 0.1), {});
  // 4 s along x at 1 m/s, one piece; a neighbour flying with the drone 1 m off at BEARING (deg,
  // from the direction of flight).
  BoundaryState head, tail;
  head.position = Eigen::Vector3d(0, 0, 1);
  head.velocity = tail.velocity = Eigen::Vector3d(1, 0, 0);
  tail.position = Eigen::Vector3d(4, 0, 1);
  const auto comfort = [&](double bearing_deg) {
    const double b = bearing_deg * M_PI / 180;
    const std::vector<PredictedNeighbour> beside = {PredictedNeighbour::constant_velocity(
        head.position + Eigen::Vector3d(std::cos(b), std::sin(b), 0), {1, 0, 0}, 0.0, 100, 0.7)};
    CostParams params;
    params.comfort_distance = 1.5;
    TrajectoryCost cost(head, tail, 1, empty, beside, params);
    const Eigen::VectorXd x = cost.pack(Eigen::Matrix3Xd(3, 0), Eigen::VectorXd::Constant(1, 4.0));
    cost.evaluate(x.data(), nullptr);
    EXPECT_EQ(cost.breakdown().swarm, 0) << "1 m is outside C_s + margin";
    return cost.breakdown().comfort;
  };
  // (1.5^2 - 1^2)^3 over 4 s, weight 20, in full beside and behind.
  const double full = 20 * std::pow(1.5 * 1.5 - 1.0, 3) * 4;
  EXPECT_NEAR(comfort(90), full, 1e-6 * full);
  EXPECT_NEAR(comfort(-90), full, 1e-6 * full);
  EXPECT_NEAR(comfort(180), full, 1e-6 * full);
  EXPECT_NEAR(comfort(76), full, 1e-6 * full);
  EXPECT_EQ(comfort(0), 0);
  EXPECT_EQ(comfort(44), 0);
  EXPECT_GT(comfort(60), 0.2 * full);
  EXPECT_LT(comfort(60), 0.8 * full);
}
