#include "mpcde/traj_optimizer/minco.hpp"

#include <stdexcept>

namespace mpcde::traj_optimizer {
namespace {

constexpr int kN = Minco::kCoefficients;
// The six constraints at the junction of pieces i and i+1, as derivative orders, in the order of
// their rows 6i+3 .. 6i+8: jerk and snap continuity, position = q_i, then position, velocity and
// acceleration continuity. This order puts a nonzero on every diagonal entry (the coefficient of
// power 3, 4, 5 of piece i, then of power 0, 1, 2 of piece i+1), so LU needs no pivoting.
constexpr int kJunctionOrders[6] = {3, 4, 0, 0, 1, 2};
constexpr int kWaypointRow = 2;  // which of the six is the waypoint (no term of piece i+1)
// The system's rows reach at most six columns either side of the diagonal.
constexpr int kBandwidth = 6;

}  // namespace

void Minco::set_boundary(const BoundaryState& head, const BoundaryState& tail, int pieces) {
  if (pieces < 1) throw std::invalid_argument("Minco: at least one piece");
  head_ = head;
  tail_ = tail;
  pieces_ = pieces;
}

void Minco::generate(const Eigen::Matrix3Xd& inner_points, const Eigen::VectorXd& durations) {
  const int m = pieces_;
  if (inner_points.cols() != m - 1 || durations.size() != m) {
    throw std::invalid_argument("Minco: expected pieces-1 inner points and pieces durations");
  }
  durations_ = durations;
  system_.reset(kN * m, kBandwidth, kBandwidth);
  coefficients_.setZero(kN * m, 3);
  double beta[kN];
  // Only powers j >= order are written: the zeros below them lie outside the band.
  auto put = [&](int row, int piece, int order, double t, double sign) {
    quintic_basis(order, t, beta);
    for (int j = order; j < kN; ++j) system_(row, kN * piece + j) = sign * beta[j];
  };

  const Eigen::Vector3d head[3] = {head_.position, head_.velocity, head_.acceleration};
  const Eigen::Vector3d tail[3] = {tail_.position, tail_.velocity, tail_.acceleration};
  for (int d = 0; d < 3; ++d) {
    put(d, 0, d, 0.0, 1.0);
    coefficients_.row(d) = head[d].transpose();
  }
  for (int i = 0; i + 1 < m; ++i) {
    for (int r = 0; r < 6; ++r) {
      const int row = kN * i + 3 + r;
      put(row, i, kJunctionOrders[r], durations(i), 1.0);
      if (r != kWaypointRow) put(row, i + 1, kJunctionOrders[r], 0.0, -1.0);
    }
    coefficients_.row(kN * i + 3 + kWaypointRow) = inner_points.col(i).transpose();
  }
  for (int d = 0; d < 3; ++d) {
    put(kN * m - 3 + d, m - 1, d, durations(m - 1), 1.0);
    coefficients_.row(kN * m - 3 + d) = tail[d].transpose();
  }
  system_.factorise();
  system_.solve(coefficients_);
}

double Minco::jerk_energy() const {
  double energy = 0;
  for (int k = 0; k < pieces_; ++k) {
    const Eigen::RowVector3d c3 = coefficients_.row(kN * k + 3);
    const Eigen::RowVector3d c4 = coefficients_.row(kN * k + 4);
    const Eigen::RowVector3d c5 = coefficients_.row(kN * k + 5);
    const double t1 = durations_(k), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    // Integral over [0, T] of |6 c3 + 24 c4 t + 60 c5 t^2|^2.
    energy += 36 * c3.squaredNorm() * t1 + 144 * c3.dot(c4) * t2 +
              (192 * c4.squaredNorm() + 240 * c3.dot(c5)) * t3 + 720 * c4.dot(c5) * t4 +
              720 * c5.squaredNorm() * t5;
  }
  return energy;
}

void Minco::add_jerk_energy_gradient(double weight, Eigen::MatrixX3d& grad_coefficients,
                                     Eigen::VectorXd& grad_durations) const {
  for (int k = 0; k < pieces_; ++k) {
    const Eigen::RowVector3d c3 = coefficients_.row(kN * k + 3);
    const Eigen::RowVector3d c4 = coefficients_.row(kN * k + 4);
    const Eigen::RowVector3d c5 = coefficients_.row(kN * k + 5);
    const double t1 = durations_(k), t2 = t1 * t1, t3 = t2 * t1, t4 = t3 * t1, t5 = t4 * t1;
    grad_coefficients.row(kN * k + 3) += weight * (72 * c3 * t1 + 144 * c4 * t2 + 240 * c5 * t3);
    grad_coefficients.row(kN * k + 4) += weight * (144 * c3 * t2 + 384 * c4 * t3 + 720 * c5 * t4);
    grad_coefficients.row(kN * k + 5) += weight * (240 * c3 * t3 + 720 * c4 * t4 + 1440 * c5 * t5);
    grad_durations(k) += weight * (36 * c3.squaredNorm() + 288 * c3.dot(c4) * t1 +
                                   (576 * c4.squaredNorm() + 720 * c3.dot(c5)) * t2 +
                                   2880 * c4.dot(c5) * t3 + 3600 * c5.squaredNorm() * t4);
  }
}

void Minco::propagate_gradient(Eigen::MatrixX3d& grad_coefficients, Eigen::VectorXd& grad_durations,
                               Eigen::Matrix3Xd& grad_inner_points) const {
  // A(T) c = b(q): with the adjoint A^T lambda = dJ/dc, dJ/db = lambda and
  // dJ/dT_k = partial dJ/dT_k - lambda^T (dA/dT_k) c.
  Eigen::MatrixX3d& lambda = grad_coefficients;
  system_.solve_transposed(lambda);
  const int m = pieces_;
  grad_inner_points.resize(3, m - 1);
  double beta[kN];
  // Row ROW evaluates derivative ORDER of piece K at T_k; its T_k-derivative is order + 1.
  auto subtract = [&](int row, int k, int order) {
    quintic_basis(order + 1, durations_(k), beta);
    const Eigen::Map<const Eigen::Matrix<double, 1, kN>> b(beta);
    grad_durations(k) -= lambda.row(row).dot(b * coefficients_.middleRows<kN>(kN * k));
  };
  for (int i = 0; i + 1 < m; ++i) {
    for (int r = 0; r < 6; ++r) subtract(kN * i + 3 + r, i, kJunctionOrders[r]);
    grad_inner_points.col(i) = lambda.row(kN * i + 3 + kWaypointRow).transpose();
  }
  for (int d = 0; d < 3; ++d) subtract(kN * m - 3 + d, m - 1, d);
}

trajectory::PolynomialTrajectory Minco::to_trajectory(int64_t start_utime) const {
  std::vector<double> durations(durations_.data(), durations_.data() + pieces_);
  std::vector<trajectory::PolynomialTrajectory::Coefficients> pieces(pieces_);
  for (int k = 0; k < pieces_; ++k) pieces[k] = coefficients_.middleRows<kN>(kN * k).transpose();
  return trajectory::PolynomialTrajectory(start_utime, std::move(durations), std::move(pieces));
}

}  // namespace mpcde::traj_optimizer
