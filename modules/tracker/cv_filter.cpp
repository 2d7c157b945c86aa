#include "mpcde/tracker/cv_filter.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <algorithm>

namespace mpcde::tracker {
namespace {

using Matrix63d = Eigen::Matrix<double, 6, 3>;

// The shortest prediction interval worth adapting on: below it a correction says nothing about
// noise per second.
constexpr double kMinAdaptationIntervalS = 1e-4;

Matrix6d symmetric(const Matrix6d& m) { return 0.5 * (m + m.transpose()); }

}  // namespace

Matrix6d constant_velocity_transition(double dt) {
  Matrix6d f = Matrix6d::Identity();
  f.topRightCorner<3, 3>().diagonal().setConstant(dt);
  return f;
}

Matrix6d white_acceleration_noise(double spectral_density, double dt) {
  Matrix6d q = Matrix6d::Zero();
  const Eigen::Matrix3d i3 = Eigen::Matrix3d::Identity();
  q.topLeftCorner<3, 3>() = i3 * (dt * dt * dt / 3.0);
  q.topRightCorner<3, 3>() = i3 * (dt * dt / 2.0);
  q.bottomLeftCorner<3, 3>() = i3 * (dt * dt / 2.0);
  q.bottomRightCorner<3, 3>() = i3 * dt;
  return spectral_density * q;
}

ConstantVelocityFilter::ConstantVelocityFilter(const Eigen::Vector3d& position,
                                               const Eigen::Matrix3d& position_covariance,
                                               double initial_speed_std, const FilterConfig& config)
    : config_(config) {
  x_ << position, Eigen::Vector3d::Zero();
  p_.setZero();
  p_.topLeftCorner<3, 3>() = position_covariance;
  p_.bottomRightCorner<3, 3>().diagonal().setConstant(initial_speed_std * initial_speed_std);
  // Start from the configured density: white acceleration per second of prediction.
  adapted_noise_rate_.setZero();
  adapted_noise_rate_.bottomRightCorner<3, 3>().diagonal().setConstant(
      std::max(0.0, config_.spectral_density - config_.floor_spectral_density));
}

Matrix6d ConstantVelocityFilter::process_noise(double dt) const {
  if (!config_.adaptive) return white_acceleration_noise(config_.spectral_density, dt);
  return white_acceleration_noise(config_.floor_spectral_density, dt) + adapted_noise_rate_ * dt;
}

void ConstantVelocityFilter::predict(double dt) {
  const Matrix6d f = constant_velocity_transition(dt);
  x_ = f * x_;
  p_ = symmetric(f * p_ * f.transpose() + process_noise(dt));
  predicted_since_update_s_ += dt;
}

Innovation ConstantVelocityFilter::innovation(const Eigen::Vector3d& z,
                                              const Eigen::Matrix3d& r) const {
  Innovation in;
  in.residual = z - x_.head<3>();
  in.covariance = p_.topLeftCorner<3, 3>() + r;
  const Eigen::LDLT<Eigen::Matrix3d> s(in.covariance);
  in.squared_mahalanobis = in.residual.dot(s.solve(in.residual));
  in.log_determinant = s.vectorD().array().log().sum();
  return in;
}

void ConstantVelocityFilter::limit_speed(double max_speed) {
  const double speed = x_.tail<3>().norm();
  if (speed > max_speed) x_.tail<3>() *= max_speed / speed;
}

void ConstantVelocityFilter::update(const Eigen::Vector3d& z, const Eigen::Matrix3d& r) {
  const Eigen::Vector3d residual = z - x_.head<3>();
  // K = P H^T S^-1, with H = [I 0] selecting the position columns.
  const Eigen::Matrix3d s = p_.topLeftCorner<3, 3>() + r;
  const Matrix63d gain = s.ldlt().solve(p_.leftCols<3>().transpose()).transpose();
  x_ += gain * residual;
  // Joseph form: stays symmetric positive definite under rounding.
  Matrix6d i_kh = Matrix6d::Identity();
  i_kh.leftCols<3>() -= gain;
  p_ = symmetric(i_kh * p_ * i_kh.transpose() + gain * r * gain.transpose());
  if (config_.adaptive) adapt_process_noise(gain, residual);
  predicted_since_update_s_ = 0;
}

void ConstantVelocityFilter::adapt_process_noise(const Matrix63d& gain,
                                                 const Eigen::Vector3d& residual) {
  if (predicted_since_update_s_ < kMinAdaptationIntervalS) return;
  // Covariance matching mapped through the gain (paper reading R2): the state correction K d is
  // what the model failed to predict over the last interval.
  const Vector6d correction = gain * residual;
  const Matrix6d estimate = correction * correction.transpose() / predicted_since_update_s_;
  const double a = config_.ema_weight_new;
  // An average of positive semi-definite terms stays positive semi-definite.
  adapted_noise_rate_ = symmetric((1 - a) * adapted_noise_rate_ + a * estimate);
  // Ceiling: a run of wild innovations (clutter inside a coasting track's gate) must not open
  // the gate without bound.
  const double largest_velocity_density =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(adapted_noise_rate_.bottomRightCorner<3, 3>(),
                                                     Eigen::EigenvaluesOnly)
          .eigenvalues()
          .maxCoeff();
  if (largest_velocity_density > config_.ceiling_spectral_density) {
    adapted_noise_rate_ *= config_.ceiling_spectral_density / largest_velocity_density;
  }
}

}  // namespace mpcde::tracker
