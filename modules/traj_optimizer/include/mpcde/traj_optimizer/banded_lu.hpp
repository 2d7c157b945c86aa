// A square banded matrix with its in-place LU factorisation (no pivoting) and the solves with it
// and with its transpose: what MINCO needs to map waypoints to coefficients and gradients back,
// both in O(n * lower * upper).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace mpcde::traj_optimizer {

class BandedLu {
 public:
  // An N x N zero matrix whose nonzeros lie in LOWER diagonals below and UPPER above the diagonal.
  void reset(int n, int lower, int upper);
  // Entry (ROW, COL); it must lie in the band.
  double& operator()(int r, int c) { return row(r)[c]; }
  double operator()(int r, int c) const { return row(r)[c]; }

  // Factorises in place. Without pivoting: the caller orders rows so that no pivot vanishes.
  void factorise();
  // After factorise(): overwrites B with the solution of A X = B, or of A^T X = B.
  void solve(Eigen::MatrixX3d& b) const;
  void solve_transposed(Eigen::MatrixX3d& b) const;

 private:
  // Row R's storage, offset so that it is indexed by the column (valid inside the band only).
  double* row(int r) { return band_.data() + std::ptrdiff_t(r) * width_ + lower_ - r; }
  const double* row(int r) const { return band_.data() + std::ptrdiff_t(r) * width_ + lower_ - r; }

  int n_ = 0, lower_ = 0, upper_ = 0, width_ = 0;
  std::vector<double> band_;  // row-major, each row's band from col = row - lower
};

}  // namespace mpcde::traj_optimizer
