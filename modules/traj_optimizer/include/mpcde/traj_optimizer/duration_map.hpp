// Durations as unconstrained variables: T = T(tau) > 0 is the C2 diffeomorphism of Wang et al.
// (T-RO 2022, Sec. VI-B), quadratic for tau > 0 and rational for tau <= 0. Unlike exp(tau) it
// grows only quadratically, so a long line-search step cannot explode a duration.
#pragma once

#include <cmath>

namespace mpcde::traj_optimizer {

inline double duration_of(double tau) {
  return tau > 0 ? (0.5 * tau + 1.0) * tau + 1.0 : 1.0 / ((0.5 * tau - 1.0) * tau + 1.0);
}

// dT/dtau.
inline double duration_derivative(double tau) {
  if (tau > 0) return tau + 1.0;
  const double denominator = (0.5 * tau - 1.0) * tau + 1.0;
  return (1.0 - tau) / (denominator * denominator);
}

// The inverse map: tau with duration_of(tau) == DURATION (> 0).
inline double tau_of(double duration) {
  return duration > 1.0 ? std::sqrt(2.0 * duration - 1.0) - 1.0
                        : 1.0 - std::sqrt(2.0 / duration - 1.0);
}

}  // namespace mpcde::traj_optimizer
