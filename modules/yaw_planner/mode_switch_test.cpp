#include "mpcde/yaw_planner/mode_switch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mpcde::yaw_planner;

namespace {

constexpr double kThreshold = 1.2 * M_PI / 2.0;  // tau_t
constexpr double kBand = 0.1;

int switches_over(MarginSwitch& s, double centre, double amplitude, int samples) {
  int switches = 0;
  bool state = s.generous();
  for (int k = 0; k < samples; ++k) {
    const bool next = s.update(centre + amplitude * std::sin(0.7 * k));
    switches += next != state;
    state = next;
  }
  return switches;
}

}  // namespace

TEST(MarginSwitch, ThresholdIsTheHalfTurnWithSlack) { EXPECT_NEAR(kThreshold, 1.885, 1e-3); }

TEST(MarginSwitch, SwitchesOnlyOutsideTheBand) {
  MarginSwitch s(kThreshold, kBand);
  EXPECT_FALSE(s.generous());  // starts tight
  EXPECT_FALSE(s.update(kThreshold + 0.09));
  EXPECT_TRUE(s.update(kThreshold + kBand));
  EXPECT_TRUE(s.update(kThreshold + 0.01));
  EXPECT_FALSE(s.update(kThreshold));
  EXPECT_FALSE(s.update(kThreshold + 0.05));
  EXPECT_TRUE(s.update(5));
  EXPECT_FALSE(s.update(std::numeric_limits<double>::quiet_NaN()));
}

TEST(MarginSwitch, NoChatteringOnAMarginOscillatingAroundTheThreshold) {
  MarginSwitch s(kThreshold, kBand);
  // Around tau_t, never reaching tau_t + 0.1: tracking throughout.
  EXPECT_EQ(switches_over(s, kThreshold, 0.08, 1000), 0);
  EXPECT_FALSE(s.generous());
  // Around the middle of the band, never leaving it: whatever the state, it is kept.
  EXPECT_EQ(switches_over(s, kThreshold + 0.05, 0.045, 1000), 0);
  s.update(kThreshold + 1);
  EXPECT_EQ(switches_over(s, kThreshold + 0.05, 0.045, 1000), 0);
  EXPECT_TRUE(s.generous());
  // Sweeping across the whole band switches once per crossing, not per sample.
  const int crossings = switches_over(s, kThreshold + 0.05, 0.2, 1000);
  EXPECT_GT(crossings, 0);
  EXPECT_LT(crossings, 1000 / 4);
}

TEST(ChooseMode, FollowsAlgorithmOne) {
  const ModeRules paper;
  EXPECT_EQ(choose_mode(paper, {false, 0, 0, false}), Mode::kTracking);
  EXPECT_EQ(choose_mode(paper, {false, 2, 2, false}), Mode::kTracking);
  EXPECT_EQ(choose_mode(paper, {true, 0, 0, false}), Mode::kExploring);  // paper reading R5
  EXPECT_EQ(choose_mode(paper, {true, 2, 2, false}), Mode::kObserving);
  EXPECT_EQ(choose_mode(paper, {true, 2, 1, false}), Mode::kExploring);
  EXPECT_EQ(choose_mode(paper, {true, 2, 2, true}), Mode::kTracking);
}

TEST(ChooseMode, AblationsDropOneModeEach) {
  ModeRules no_tracking;
  no_tracking.enable_tracking = false;
  EXPECT_EQ(choose_mode(no_tracking, {false, 0, 0, false}), Mode::kExploring);
  EXPECT_EQ(choose_mode(no_tracking, {false, 1, 1, false}), Mode::kObserving);
  ModeRules no_exploring;
  no_exploring.enable_exploring = false;
  EXPECT_EQ(choose_mode(no_exploring, {true, 0, 0, false}), Mode::kTracking);
  EXPECT_EQ(choose_mode(no_exploring, {true, 2, 1, false}), Mode::kTracking);
  EXPECT_EQ(choose_mode(no_exploring, {true, 2, 2, false}), Mode::kObserving);
  ModeRules no_observing;
  no_observing.enable_observing = false;
  EXPECT_EQ(choose_mode(no_observing, {true, 2, 2, false}), Mode::kExploring);
  ModeRules none;
  none.enable_tracking = none.enable_exploring = none.enable_observing = false;
  EXPECT_EQ(choose_mode(none, {false, 1, 1, false}), Mode::kTracking);
}

TEST(ChooseMode, BaselinesIgnoreTheMargin) {
  ModeRules zhou;
  zhou.kind = PlannerKind::kZhou;
  EXPECT_EQ(choose_mode(zhou, {false, 2, 2, false}), Mode::kExploring);
  EXPECT_EQ(choose_mode(zhou, {false, 0, 0, true}), Mode::kTracking);
  ModeRules heading;
  heading.kind = PlannerKind::kHeading;
  EXPECT_EQ(choose_mode(heading, {true, 2, 2, false}), Mode::kTracking);
  EXPECT_EQ(choose_mode(heading, {true, 0, 0, false}), Mode::kTracking);
}
