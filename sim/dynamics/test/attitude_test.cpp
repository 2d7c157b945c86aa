#include "mpcde/sim/attitude.hpp"

#include "test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <ostream>
#include <string>

namespace mpcde::sim {
namespace {

using test::kPi;

template <typename Case>
std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  return info.param.name;
}

struct Orientation {
  const char* name;
  double tilt;            // angle of z_B from W z
  double tilt_direction;  // heading toward which z_B leans
  double yaw;
};

void PrintTo(const Orientation& o, std::ostream* os) {
  *os << "tilt " << o.tilt << " toward " << o.tilt_direction << ", yaw " << o.yaw;
}

class AttitudeFrom : public ::testing::TestWithParam<Orientation> {};

TEST_P(AttitudeFrom, HasTheGivenThrustAxisAndYawAtAnyTilt) {
  const Orientation o = GetParam();
  const Eigen::Vector3d z(std::sin(o.tilt) * std::cos(o.tilt_direction),
                          std::sin(o.tilt) * std::sin(o.tilt_direction), std::cos(o.tilt));
  const Eigen::Quaterniond q = attitude_from(3.0 * z, o.yaw);

  EXPECT_NEAR(q.norm(), 1.0, 1e-12);
  EXPECT_LT((q * Eigen::Vector3d::UnitZ() - z).norm(), 1e-12);
  EXPECT_NEAR(tilt_of(q), o.tilt, 1e-9);
  EXPECT_NEAR(wrap_angle(yaw_of(q) - o.yaw), 0.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(sim_dynamics, AttitudeFrom,
                         ::testing::Values(Orientation{"level", 0, 0, 0},
                                           Orientation{"level_yawed", 0, 0, 2.5},
                                           Orientation{"small", 0.3, 0.4, -1.0},
                                           Orientation{"at_limit", 0.7, 2.0, 3.1},
                                           Orientation{"at_limit_across_pi", 0.7, -2.8, -3.1},
                                           Orientation{"near_sideways", 1.5, 1.0, 0.2},
                                           Orientation{"inverted", 2.5, -0.5, 1.3},
                                           Orientation{"upside_down", kPi, 0, 0.7}),
                         case_name<Orientation>);

class YawOf : public ::testing::TestWithParam<double> {};

TEST_P(YawOf, FallsBackToBodyYWhereBodyXIsVertical) {
  // Pitched nose-up by 90 degrees: body x points up, body y keeps the heading.
  const double heading = GetParam();
  const Eigen::Quaterniond q = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(-kPi / 2, Eigen::Vector3d::UnitY());
  EXPECT_NEAR(wrap_angle(yaw_of(q) - heading), 0.0, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(sim_dynamics, YawOf, ::testing::Values(0.6, -2.0, 3.1),
                         [](const ::testing::TestParamInfo<double>& info) {
                           return "heading" + std::to_string(info.index);
                         });

}  // namespace
}  // namespace mpcde::sim
