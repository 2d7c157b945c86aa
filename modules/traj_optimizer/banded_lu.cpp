#include "mpcde/traj_optimizer/banded_lu.hpp"

#include <algorithm>

namespace mpcde::traj_optimizer {

void BandedLu::reset(int n, int lower, int upper) {
  n_ = n;
  lower_ = lower;
  upper_ = upper;
  width_ = lower + upper + 1;
  band_.assign(std::size_t(n) * std::size_t(width_), 0.0);
}

void BandedLu::factorise() {
  // Doolittle elimination: L (unit diagonal) below, U on and above the diagonal. Fill-in stays
  // inside the band because no rows are exchanged.
  for (int k = 0; k < n_; ++k) {
    const double* pivot_row = row(k);
    const int last_row = std::min(k + lower_, n_ - 1);
    const int last_col = std::min(k + upper_, n_ - 1);
    for (int i = k + 1; i <= last_row; ++i) {
      double* r = row(i);
      if (r[k] == 0.0) continue;
      r[k] /= pivot_row[k];
      const double factor = r[k];
      for (int j = k + 1; j <= last_col; ++j) r[j] -= factor * pivot_row[j];
    }
  }
}

// The right-hand sides are three columns: each row's three sums are kept in registers.
void BandedLu::solve(Eigen::MatrixX3d& b) const {
  double* x = b.col(0).data();
  double* y = b.col(1).data();
  double* z = b.col(2).data();
  for (int i = 0; i < n_; ++i) {  // L y = b
    const double* r = row(i);
    double sx = x[i], sy = y[i], sz = z[i];
    for (int k = std::max(0, i - lower_); k < i; ++k) {
      sx -= r[k] * x[k];
      sy -= r[k] * y[k];
      sz -= r[k] * z[k];
    }
    x[i] = sx, y[i] = sy, z[i] = sz;
  }
  for (int i = n_ - 1; i >= 0; --i) {  // U x = y
    const double* r = row(i);
    double sx = x[i], sy = y[i], sz = z[i];
    for (int k = i + 1; k <= std::min(i + upper_, n_ - 1); ++k) {
      sx -= r[k] * x[k];
      sy -= r[k] * y[k];
      sz -= r[k] * z[k];
    }
    x[i] = sx / r[i], y[i] = sy / r[i], z[i] = sz / r[i];
  }
}

void BandedLu::solve_transposed(Eigen::MatrixX3d& b) const {
  double* x = b.col(0).data();
  double* y = b.col(1).data();
  double* z = b.col(2).data();
  for (int i = 0; i < n_; ++i) {  // U^T z = b
    double sx = x[i], sy = y[i], sz = z[i];
    for (int k = std::max(0, i - upper_); k < i; ++k) {
      const double u = row(k)[i];
      sx -= u * x[k];
      sy -= u * y[k];
      sz -= u * z[k];
    }
    const double diagonal = row(i)[i];
    x[i] = sx / diagonal, y[i] = sy / diagonal, z[i] = sz / diagonal;
  }
  for (int i = n_ - 1; i >= 0; --i) {  // L^T x = z
    double sx = x[i], sy = y[i], sz = z[i];
    for (int k = i + 1; k <= std::min(i + lower_, n_ - 1); ++k) {
      const double l = row(k)[i];
      sx -= l * x[k];
      sy -= l * y[k];
      sz -= l * z[k];
    }
    x[i] = sx, y[i] = sy, z[i] = sz;
  }
}

}  // namespace mpcde::traj_optimizer
