// Constant-velocity Kalman filter of one neighbour (paper Eqs. 9-10): state [p, v] in W,
// position measurements. Optionally adapts its process noise by covariance matching.
#pragma once

#include <Eigen/Core>

namespace mpcde::tracker {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// F(dt) of Eq. 9.
Matrix6d constant_velocity_transition(double dt);
// Discretised continuous white-noise acceleration of spectral density Q_PSD (m^2/s^3) over DT:
// Q_PSD * [[dt^3/3, dt^2/2], [dt^2/2, dt]] per axis.
Matrix6d white_acceleration_noise(double spectral_density, double dt);

struct FilterConfig {
  // true: adaptive process noise (AKF); false: the fixed white-acceleration Q (plain KF).
  bool adaptive = true;
  // m^2/s^3: the plain KF's Q, and the AKF's starting estimate.
  double spectral_density = 2.0;
  // Weight of the newest covariance-matching estimate in the AKF's moving average (paper: 0.3).
  double ema_weight_new = 0.3;
  // m^2/s^3: the AKF's Q is never below the white-acceleration Q of this density...
  double floor_spectral_density = 0.2;
  // ...and its adapted part's velocity block never above this density (per axis).
  double ceiling_spectral_density = 100.0;
};

struct Innovation {
  Eigen::Vector3d residual;    // d = z - H x_{k|k-1}
  Eigen::Matrix3d covariance;  // S = H P H^T + R
  double squared_mahalanobis;  // d^T S^-1 d
  double log_determinant;      // ln det S
};

class ConstantVelocityFilter {
 public:
  // Starts at POSITION with covariance POSITION_COVARIANCE, velocity 0 with an isotropic
  // standard deviation INITIAL_SPEED_STD (m/s).
  ConstantVelocityFilter(const Eigen::Vector3d& position,
                         const Eigen::Matrix3d& position_covariance, double initial_speed_std,
                         const FilterConfig& config);

  // Propagates the state DT seconds (DT >= 0) with Eq. 9.
  void predict(double dt);
  // Innovation of a position measurement Z with covariance R against the current prediction.
  Innovation innovation(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) const;
  // Measurement update (Eq. 10); the AKF then re-estimates its process noise from it.
  void update(const Eigen::Vector3d& z, const Eigen::Matrix3d& r);
  // Scales the velocity down to MAX_SPEED if it is faster (the estimate projected onto what the
  // target can do); the covariance is kept.
  void limit_speed(double max_speed);

  const Vector6d& state() const { return x_; }
  const Matrix6d& covariance() const { return p_; }
  Eigen::Vector3d position() const { return x_.head<3>(); }
  Eigen::Vector3d velocity() const { return x_.tail<3>(); }
  // The Q that a prediction over DT adds.
  Matrix6d process_noise(double dt) const;

 private:
  void adapt_process_noise(const Eigen::Matrix<double, 6, 3>& gain,
                           const Eigen::Vector3d& residual);

  FilterConfig config_;
  Vector6d x_;
  Matrix6d p_;
  // AKF: the adapted part of Q per second of prediction, so that missed frames (longer
  // prediction intervals) get proportionally more noise.
  Matrix6d adapted_noise_rate_;
  double predicted_since_update_s_ = 0;  // the interval the next innovation spans
};

}  // namespace mpcde::tracker
