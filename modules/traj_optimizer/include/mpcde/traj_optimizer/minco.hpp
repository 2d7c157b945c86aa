// MINCO for s = 3 (Wang et al., "Geometrically Constrained Trajectory Optimization for
// Multicopters", T-RO 2022): the minimum-jerk trajectory through inner waypoints q with piece
// durations T and fixed start and end states (position, velocity, acceleration) is a piecewise
// quintic whose coefficients solve one banded linear system, c = M(q, T). The same factorisation
// carries the gradient of any cost of (c, T) back to (q, T) through the system's adjoint.
#pragma once

#include "mpcde/traj_optimizer/banded_lu.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"

#include <Eigen/Core>

#include <cstdint>

namespace mpcde::traj_optimizer {

struct BoundaryState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
};

// The natural basis beta(t) = (1, t, ..., t^5) differentiated ORDER (0 to 5) times at T, into
// OUT[6]. Inline: the cost evaluates it at every sample, with ORDER a constant.
inline void quintic_basis(int order, double t, double out[6]) {
  // j! / (j - order)!: the factor of t^(j - order) in the ORDER-th derivative of t^j.
  static constexpr double kFallingFactorial[6][6] = {
      {1, 1, 1, 1, 1, 1},   {0, 1, 2, 3, 4, 5},    {0, 0, 2, 6, 12, 20},
      {0, 0, 0, 6, 24, 60}, {0, 0, 0, 0, 24, 120}, {0, 0, 0, 0, 0, 120}};
  const double t2 = t * t, t3 = t2 * t;
  const double power[6] = {1, t, t2, t3, t3 * t, t3 * t2};
  for (int j = 0; j < 6; ++j) out[j] = j >= order ? kFallingFactorial[order][j] * power[j - order] : 0.0;
}

class Minco {
 public:
  static constexpr int kCoefficients = 6;  // per piece and axis: quintic

  // Fixes the start and end states and the number of pieces (at least one).
  void set_boundary(const BoundaryState& head, const BoundaryState& tail, int pieces);
  // Solves for the coefficients through INNER_POINTS (3 x pieces-1) with DURATIONS (pieces, > 0).
  void generate(const Eigen::Matrix3Xd& inner_points, const Eigen::VectorXd& durations);

  int pieces() const { return pieces_; }
  // Rows 6k .. 6k+5 are piece k's coefficients, ascending powers; columns are x, y, z.
  const Eigen::MatrixX3d& coefficients() const { return coefficients_; }
  const Eigen::VectorXd& durations() const { return durations_; }

  // Control effort: sum over pieces of the integral of |jerk|^2.
  double jerk_energy() const;
  // Adds WEIGHT times the partial derivatives of jerk_energy() with respect to the coefficients
  // (at fixed durations) and to the durations (at fixed coefficients).
  void add_jerk_energy_gradient(double weight, Eigen::MatrixX3d& grad_coefficients,
                                Eigen::VectorXd& grad_durations) const;

  // On entry: the partial derivatives of a cost J(c, T) with respect to the coefficients and to
  // the durations. On exit GRAD_DURATIONS and GRAD_INNER_POINTS (3 x pieces-1) hold the total
  // derivatives of J(M(q, T), T); GRAD_COEFFICIENTS is used as workspace.
  void propagate_gradient(Eigen::MatrixX3d& grad_coefficients, Eigen::VectorXd& grad_durations,
                          Eigen::Matrix3Xd& grad_inner_points) const;

  trajectory::PolynomialTrajectory to_trajectory(int64_t start_utime) const;

 private:
  BoundaryState head_, tail_;
  int pieces_ = 0;
  Eigen::VectorXd durations_;
  Eigen::MatrixX3d coefficients_;
  BandedLu system_;
};

}  // namespace mpcde::traj_optimizer
