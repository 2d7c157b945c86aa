#include "mpcde/trajectory/polynomial_trajectory.hpp"

#include <gtest/gtest.h>

using mpcde::trajectory::PolynomialTrajectory;

namespace {

// Rest-to-rest quintic from 0 to 1 in 1 s along x: 10 t^3 - 15 t^4 + 6 t^5.
PolynomialTrajectory unit_quintic(int pieces = 1) {
  std::vector<double> durations;
  std::vector<PolynomialTrajectory::Coefficients> coefficients;
  for (int k = 0; k < pieces; ++k) {
    PolynomialTrajectory::Coefficients c = PolynomialTrajectory::Coefficients::Zero();
    c.row(0) << k, 0, 0, 10, -15, 6;
    c(2, 0) = 1.0;  // constant height
    durations.push_back(1.0);
    coefficients.push_back(c);
  }
  return PolynomialTrajectory(2000000, durations, coefficients);
}

}  // namespace

TEST(PolynomialTrajectory, EvaluatesPositionAndDerivatives) {
  const auto traj = unit_quintic();
  const auto mid = traj.at(0.5);
  EXPECT_NEAR(mid.position.x(), 0.5, 1e-12);
  EXPECT_NEAR(mid.velocity.x(), 30 * 0.25 - 60 * 0.125 + 30 * 0.0625, 1e-12);  // 1.875
  EXPECT_NEAR(mid.acceleration.x(), 0.0, 1e-12);                               // inflection
  EXPECT_NEAR(mid.jerk.x(), 60 - 360 * 0.5 + 360 * 0.25, 1e-12);               // -30
  EXPECT_NEAR(mid.position.z(), 1.0, 1e-12);
  EXPECT_NEAR(traj.at(5.0).position.x(), 1.0, 1e-12) << "clamped past the end";
  EXPECT_NEAR(traj.at_utime(2000000 + 250000).position.x(), traj.at(0.25).position.x(), 1e-12);
}

TEST(PolynomialTrajectory, WalksAcrossPieces) {
  const auto traj = unit_quintic(3);
  EXPECT_DOUBLE_EQ(traj.duration(), 3.0);
  EXPECT_NEAR(traj.at(1.5).position.x(), 1.5, 1e-12);
  EXPECT_NEAR(traj.at(2.999999).position.x(), 3.0, 1e-5);
  EXPECT_EQ(traj.end_utime(), 5000000);
}

TEST(PolynomialTrajectory, MessageRoundTripAndValidation) {
  const auto traj = unit_quintic(2);
  auto msg = traj.to_message(7, 42);
  std::string why;
  const auto back = PolynomialTrajectory::from_message(msg, &why);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->at(1.25).position.x(), traj.at(1.25).position.x(), 1e-15);
  EXPECT_EQ(back->start_utime(), 2000000);

  msg.pieces[1].duration_s = -1;
  EXPECT_FALSE(PolynomialTrajectory::from_message(msg, &why));
  EXPECT_NE(why.find("duration"), std::string::npos);
  msg.pieces[1].duration_s = 1;
  msg.pieces[0].coefficients[1][3] = std::nan("");
  EXPECT_FALSE(PolynomialTrajectory::from_message(msg, &why));
  msg.num_pieces = 0;
  msg.pieces.clear();
  EXPECT_FALSE(PolynomialTrajectory::from_message(msg, &why));
}
