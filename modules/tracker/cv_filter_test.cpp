#include "mpcde/tracker/cv_filter.hpp"

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include <random>

using namespace mpcde::tracker;

namespace {

// Time steps with misses, as a detector gives them: mostly 40 ms, sometimes 80 or 120 ms.
struct Step {
  double dt;
  bool measured;
  Eigen::Vector3d z;
  Eigen::Matrix3d r;
};

std::vector<Step> noisy_steps(int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<> noise(0, 1);
  std::uniform_real_distribution<> unit(0, 1);
  std::vector<Step> steps;
  double t = 0;
  for (int k = 0; k < count; ++k) {
    const double dt = 0.04 * (1 + int(unit(rng) * 3));
    t += dt;
    const Eigen::Vector3d truth(std::sin(t), 0.5 * t, 1 + 0.2 * std::cos(2 * t));
    const double std_m = 0.05 + 0.1 * unit(rng);
    steps.push_back({dt, unit(rng) > 0.2,
                     truth + std_m * Eigen::Vector3d(noise(rng), noise(rng), noise(rng)),
                     Eigen::Matrix3d::Identity() * std_m * std_m});
  }
  return steps;
}

FilterConfig plain_kf(double spectral_density) {
  FilterConfig config;
  config.adaptive = false;
  config.spectral_density = spectral_density;
  return config;
}

}  // namespace

TEST(ConstantVelocityFilter, PlainFilterEqualsTextbookKalmanRecursion) {
  const double q = 2.0, speed_std = 3.0;
  const std::vector<Step> steps = noisy_steps(300, 11);
  const Eigen::Vector3d z0(0.1, -0.2, 1.0);
  const Eigen::Matrix3d r0 = Eigen::Matrix3d::Identity() * 0.01;
  ConstantVelocityFilter filter(z0, r0, speed_std, plain_kf(q));

  // The reference, written out from the textbook with nothing shared with the filter.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  x.head(3) = z0;
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(6, 6);
  p.topLeftCorner(3, 3) = r0;
  p.bottomRightCorner(3, 3) = Eigen::MatrixXd::Identity(3, 3) * speed_std * speed_std;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(3, 6);
  h.leftCols(3) = Eigen::MatrixXd::Identity(3, 3);
  for (const Step& s : steps) {
    Eigen::MatrixXd f = Eigen::MatrixXd::Identity(6, 6);
    Eigen::MatrixXd qk = Eigen::MatrixXd::Zero(6, 6);
    for (int a = 0; a < 3; ++a) {
      f(a, a + 3) = s.dt;
      qk(a, a) = q * std::pow(s.dt, 3) / 3;
      qk(a, a + 3) = qk(a + 3, a) = q * std::pow(s.dt, 2) / 2;
      qk(a + 3, a + 3) = q * s.dt;
    }
    x = f * x;
    p = f * p * f.transpose() + qk;
    filter.predict(s.dt);
    if (s.measured) {
      const Eigen::MatrixXd sk = h * p * h.transpose() + s.r;
      const Eigen::MatrixXd k = p * h.transpose() * sk.inverse();
      x = x + k * (s.z - h * x);
      p = (Eigen::MatrixXd::Identity(6, 6) - k * h) * p;
      filter.update(s.z, s.r);
    }
    ASSERT_LT((filter.state() - x).norm(), 1e-9 * (1 + x.norm()));
    ASSERT_LT((filter.covariance() - p).norm(), 1e-9 * (1 + p.norm()));
  }
}

TEST(ConstantVelocityFilter, AdaptiveNoiseIsTheGainMappedMovingAverage) {
  FilterConfig config;  // adaptive
  config.spectral_density = 2.0;
  config.floor_spectral_density = 0.5;
  config.ema_weight_new = 0.3;
  ConstantVelocityFilter filter(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 0.01, 1.0,
                                config);
  // It starts at the configured density: the floor plus the rest as white velocity noise.
  Matrix6d start_rate = Matrix6d::Zero();
  start_rate.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * (2.0 - 0.5);
  EXPECT_LT(
      (filter.process_noise(0.04) - white_acceleration_noise(0.5, 0.04) - start_rate * 0.04).norm(),
      1e-15);

  // Two predictions (a missed frame), then a measurement.
  filter.predict(0.04);
  filter.predict(0.04);
  const Eigen::Vector3d z(0.3, -0.1, 0.05);
  const Eigen::Matrix3d r = Eigen::Matrix3d::Identity() * 0.02;
  const Matrix6d p = filter.covariance();
  const Eigen::Matrix3d s = p.topLeftCorner<3, 3>() + r;
  const Eigen::Matrix<double, 6, 3> k = p.leftCols<3>() * s.inverse();
  const Vector6d correction = k * (z - filter.position());
  filter.update(z, r);

  const Matrix6d rate = 0.7 * start_rate + 0.3 * correction * correction.transpose() / 0.08;
  const double dt = 0.05;
  const Matrix6d expected = white_acceleration_noise(0.5, dt) + rate * dt;
  EXPECT_LT((filter.process_noise(dt) - expected).norm(), 1e-12 * expected.norm());
}

TEST(ConstantVelocityFilter, AdaptiveNoiseStaysSymmetricAboveItsFloorAndBelowItsCeiling) {
  FilterConfig config;
  config.floor_spectral_density = 0.2;
  config.ceiling_spectral_density = 50;
  ConstantVelocityFilter filter(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 0.01, 1.0,
                                config);
  std::vector<Step> steps = noisy_steps(400, 5);
  steps[200].z += Eigen::Vector3d(30, -20, 10);  // a wild outlier
  const double dt = 0.04;
  const Matrix6d floor = white_acceleration_noise(config.floor_spectral_density, dt);
  for (const Step& s : steps) {
    filter.predict(s.dt);
    if (s.measured) filter.update(s.z, s.r);
    const Matrix6d q = filter.process_noise(dt);
    ASSERT_LT((q - q.transpose()).norm(), 1e-12 * q.norm());
    const Eigen::SelfAdjointEigenSolver<Matrix6d> above_floor(q - floor);
    ASSERT_GT(above_floor.eigenvalues().minCoeff(), -1e-12 * q.norm());
    const Matrix6d adapted_rate = (q - floor) / dt;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> velocity_block(
        adapted_rate.bottomRightCorner<3, 3>());
    ASSERT_LE(velocity_block.eigenvalues().maxCoeff(),
              config.ceiling_spectral_density * (1 + 1e-9));
    ASSERT_TRUE(filter.state().allFinite());
  }
}

TEST(ConstantVelocityFilter, AdaptiveNoiseGrowsWhenTheTargetManoeuvres) {
  FilterConfig config;
  config.spectral_density = 0.3;
  config.floor_spectral_density = 0.1;
  ConstantVelocityFilter filter(Eigen::Vector3d::Zero(), Eigen::Matrix3d::Identity() * 0.01, 1.0,
                                config);
  const double dt = 0.04;
  double t = 0;
  auto fly = [&](double seconds, auto position_at) {
    for (; seconds > 0; seconds -= dt) {
      t += dt;
      filter.predict(dt);
      filter.update(position_at(t), Eigen::Matrix3d::Identity() * 1e-4);
    }
  };
  auto speed_trace = [&] { return filter.process_noise(dt).bottomRightCorner<3, 3>().trace(); };
  fly(3.0, [](double t) { return Eigen::Vector3d(t, 0, 1); });  // straight at 1 m/s
  const double cruising = speed_trace();
  const double t_turn = t;
  fly(1.0, [&](double t) {  // a 4 m/s turn of radius 1 m: 16 m/s^2
    return Eigen::Vector3d(t_turn + std::sin(4 * (t - t_turn)), 1 - std::cos(4 * (t - t_turn)), 1);
  });
  EXPECT_GT(speed_trace(), 10 * cruising);
}

TEST(ConstantVelocityFilter, LimitSpeedScalesOnlyAFasterVelocityAndKeepsTheCovariance) {
  ConstantVelocityFilter filter(Eigen::Vector3d(1, 2, 1), Eigen::Matrix3d::Identity() * 0.01, 3.0,
                                FilterConfig{});
  filter.predict(0.04);
  filter.update(Eigen::Vector3d(1.3, 2.4, 1), Eigen::Matrix3d::Identity() * 0.01);
  const Eigen::Vector3d velocity = filter.velocity();
  const Matrix6d covariance = filter.covariance();
  ASSERT_GT(velocity.norm(), 4.0);
  filter.limit_speed(velocity.norm() + 1);  // slower than the limit: unchanged
  EXPECT_EQ(filter.velocity(), velocity);
  filter.limit_speed(4.0);
  EXPECT_NEAR(filter.velocity().norm(), 4.0, 1e-12);
  EXPECT_NEAR(filter.velocity().normalized().dot(velocity.normalized()), 1.0, 1e-12);
  EXPECT_EQ(filter.covariance(), covariance);
  EXPECT_EQ(filter.position(), filter.state().head<3>());
}
