#include "mpcde/traj_optimizer/duration_map.hpp"
#include "mpcde/traj_optimizer/minco.hpp"

#include <gtest/gtest.h>

#include <random>

using namespace mpcde::traj_optimizer;

namespace {

// Derivative ORDER of piece K at local time T.
Eigen::Vector3d derivative(const Minco& minco, int k, int order, double t) {
  double beta[6];
  quintic_basis(order, t, beta);
  return (Eigen::Map<const Eigen::Matrix<double, 1, 6>>(beta) *
          minco.coefficients().middleRows<6>(6 * k))
      .transpose();
}

}  // namespace

TEST(Minco, RestToRestSinglePieceIsTheMinimumJerkQuintic) {
  Minco minco;
  BoundaryState head, tail;
  tail.position = Eigen::Vector3d(1, 0, 0);
  minco.set_boundary(head, tail, 1);
  minco.generate(Eigen::Matrix3Xd(3, 0), Eigen::VectorXd::Ones(1));
  Eigen::Matrix<double, 6, 1> expected;
  expected << 0, 0, 0, 10, -15, 6;
  EXPECT_LT((minco.coefficients().col(0) - expected).norm(), 1e-12);
  EXPECT_LT(minco.coefficients().rightCols(2).norm(), 1e-12);
  EXPECT_NEAR(minco.jerk_energy(), 720.0, 1e-9);
}

TEST(Minco, MeetsBoundaryStatesWaypointsAndFourDerivativesOfContinuity) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coordinate(-3, 3), duration(0.3, 2.5);
  for (int trial = 0; trial < 20; ++trial) {
    const int pieces = 1 + trial % 7;
    BoundaryState head, tail;
    for (BoundaryState* s : {&head, &tail}) {
      for (int a = 0; a < 3; ++a) {
        s->position[a] = coordinate(rng);
        s->velocity[a] = coordinate(rng) / 2;
        s->acceleration[a] = coordinate(rng) / 3;
      }
    }
    Eigen::Matrix3Xd q(3, pieces - 1);
    Eigen::VectorXd durations(pieces);
    for (int k = 0; k < pieces; ++k) {
      durations(k) = duration(rng);
      if (k + 1 < pieces) q.col(k) << coordinate(rng), coordinate(rng), coordinate(rng);
    }
    Minco minco;
    minco.set_boundary(head, tail, pieces);
    minco.generate(q, durations);
    const double tol = 1e-8;
    EXPECT_LT((derivative(minco, 0, 0, 0) - head.position).norm(), tol);
    EXPECT_LT((derivative(minco, 0, 1, 0) - head.velocity).norm(), tol);
    EXPECT_LT((derivative(minco, 0, 2, 0) - head.acceleration).norm(), tol);
    const int last = pieces - 1;
    EXPECT_LT((derivative(minco, last, 0, durations(last)) - tail.position).norm(), tol);
    EXPECT_LT((derivative(minco, last, 1, durations(last)) - tail.velocity).norm(), tol);
    EXPECT_LT((derivative(minco, last, 2, durations(last)) - tail.acceleration).norm(), tol);
    for (int k = 0; k + 1 < pieces; ++k) {
      EXPECT_LT((derivative(minco, k, 0, durations(k)) - q.col(k)).norm(), tol);
      for (int order = 0; order <= 4; ++order) {
        const Eigen::Vector3d before = derivative(minco, k, order, durations(k));
        const Eigen::Vector3d after = derivative(minco, k + 1, order, 0);
        EXPECT_LT((before - after).norm(), tol * (1 + before.norm()))
            << "trial " << trial << " junction " << k << " derivative " << order;
      }
    }
  }
}

TEST(Minco, TrajectoryMessageFormMatchesTheCoefficients) {
  Minco minco;
  BoundaryState head, tail;
  tail.position = Eigen::Vector3d(2, 1, 0.5);
  minco.set_boundary(head, tail, 2);
  minco.generate(Eigen::Vector3d(1, 1, 1), Eigen::Vector2d(1.0, 0.5));
  const auto trajectory = minco.to_trajectory(5000000);
  EXPECT_EQ(trajectory.start_utime(), 5000000);
  EXPECT_NEAR(trajectory.duration(), 1.5, 1e-12);
  EXPECT_LT((trajectory.at(1.0).position - Eigen::Vector3d(1, 1, 1)).norm(), 1e-9);
  EXPECT_LT((trajectory.at(1.5).position - tail.position).norm(), 1e-9);
}

TEST(DurationMap, IsAPositiveC2BijectionWithItsInverse) {
  for (double tau = -5; tau <= 5; tau += 0.25) {
    const double t = duration_of(tau);
    EXPECT_GT(t, 0);
    EXPECT_NEAR(tau_of(t), tau, 1e-9);
    const double h = 1e-6;
    EXPECT_NEAR(duration_derivative(tau), (duration_of(tau + h) - duration_of(tau - h)) / (2 * h), 1e-6);
  }
  EXPECT_DOUBLE_EQ(duration_of(0), 1.0);
}
