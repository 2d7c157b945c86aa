#include "mpcde/setpoint/setpoint.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mpcde;
using namespace mpcde::setpoint;

TEST(Setpoint, EveryFieldAndModeSurvivesTheMessage) {
  for (const Mode mode : {Mode::kTrack, Mode::kHover, Mode::kBrake, Mode::kLand}) {
    Setpoint sp;
    sp.position = {1, 2, 3};
    sp.velocity = {-0.5, 0.25, 0.125};
    sp.acceleration = {0.1, -0.2, 0.3};
    sp.jerk = {4, 5, -6};
    sp.yaw = -2.5;
    sp.yaw_rate = 0.75;
    sp.mode = mode;
    const flight_setpoint_t msg = to_message(sp, 1234567);
    EXPECT_EQ(msg.utime, 1234567);
    EXPECT_EQ(msg.position[2], 3);
    EXPECT_EQ(msg.jerk[2], -6);
    const auto back = from_message(msg);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->position, sp.position);
    EXPECT_EQ(back->velocity, sp.velocity);
    EXPECT_EQ(back->acceleration, sp.acceleration);
    EXPECT_EQ(back->jerk, sp.jerk);
    EXPECT_EQ(back->yaw, sp.yaw);
    EXPECT_EQ(back->yaw_rate, sp.yaw_rate);
    EXPECT_EQ(back->mode, mode);
  }
  EXPECT_EQ(to_message(Setpoint{}, 0).mode, flight_setpoint_t::MODE_HOVER);
  EXPECT_EQ(to_message(Setpoint{{}, {}, {}, {}, 0, 0, Mode::kLand}, 0).mode, flight_setpoint_t::MODE_LAND);
}

TEST(Setpoint, AMessageWithANonFiniteValueOrAnUnknownModeIsNotASetpoint) {
  const flight_setpoint_t good = to_message(Setpoint{}, 0);
  ASSERT_TRUE(from_message(good));
  for (int field = 0; field < 6; ++field) {
    flight_setpoint_t bad = good;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    switch (field) {
      case 0: bad.position[1] = nan; break;
      case 1: bad.velocity[0] = std::numeric_limits<double>::infinity(); break;
      case 2: bad.acceleration[2] = nan; break;
      case 3: bad.jerk[1] = -std::numeric_limits<double>::infinity(); break;
      case 4: bad.yaw = nan; break;
      case 5: bad.yaw_rate = nan; break;
    }
    EXPECT_FALSE(from_message(bad)) << "field " << field;
  }
  flight_setpoint_t unknown = good;
  unknown.mode = 7;
  EXPECT_FALSE(from_message(unknown));
}
