#include "mpcde/yaw_planner/bearing_watch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

using namespace mpcde::yaw_planner;

namespace {

constexpr double kDeg = M_PI / 180;
constexpr double kFov = 85 * kDeg;
constexpr int64_t kSecond = 1000000;
constexpr double kRange = 5, kClearance = 0.7, kSpeed = 1;

// Views along YAW every 0.1 s from FROM for DURATION_S.
void look(BearingWatch& w, double yaw, int64_t from, double duration_s) {
  for (int64_t t = from; t <= from + int64_t(duration_s * kSecond); t += kSecond / 10) {
    w.record(t, yaw);
  }
}

// Flying along +x at 1 m/s among neighbours at 1 m/s; the camera turns at RATE (0: any look
// fits).
WatchSituation at(int64_t now, double speed = kSpeed, double reach = M_PI, double rate = 0) {
  return {now, 0, 0, reach, rate, speed, kSpeed, kRange, kClearance};
}
double left(const BearingWatch& w, int64_t now, double bearing, double speed = kSpeed) {
  return w.time_left_s(at(now, speed), bearing);
}
std::optional<WatchNeed> need(const BearingWatch& w, int64_t now, double reach = M_PI,
                              double rate = 0) {
  return w.most_urgent(at(now, kSpeed, reach, rate));
}

TEST(BearingWatch, ABearingNeverSeenNeedsALookFirst) {
  BearingWatch w(kFov, WatchParams{});
  const std::optional<WatchNeed> first = need(w, 0);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->time_left_s, -std::numeric_limits<double>::infinity());
  // Of the many never seen, the one nearest the camera's yaw: inside the view already.
  EXPECT_LT(std::abs(first->bearing), 0.5 * kFov);
}

TEST(BearingWatch, ASeenBearingLastsRangeOverClosingSpeed) {
  BearingWatch w(kFov, WatchParams{});
  // Bearings are 5-degree bins; these are their centres.
  const double abeam = 92.5 * kDeg, ahead_left = 47.5 * kDeg;
  look(w, 70 * kDeg, 0, 0.5);  // 30 to 110 degrees seen at 0.5 s
  // Abeam a neighbour closes at about its own speed: (5 - 0.7) m / (1 + cos 92.5) m/s from the
  // last look.
  EXPECT_NEAR(left(w, 2 * kSecond, abeam),
              (kRange - kClearance) / (kSpeed + kSpeed * std::cos(abeam)) - 1.5, 1e-9);
  // Ahead, both speeds add up.
  EXPECT_NEAR(left(w, 2 * kSecond, ahead_left),
              (kRange - kClearance) / (kSpeed + kSpeed * std::cos(ahead_left)) - 1.5, 1e-9);
  // The same bearing with the drone at a hover: the neighbour's speed alone.
  EXPECT_NEAR(left(w, 2 * kSecond, ahead_left, 0),
              (kRange - kClearance) / kSpeed - 1.5, 1e-9);
}

TEST(BearingWatch, ABearingBehindAFasterDroneNeedsNoLook) {
  BearingWatch w(kFov, WatchParams{});
  // A neighbour slower than the drone cannot close from behind: nothing to see there, however
  // long ago it was seen (never).
  EXPECT_EQ(left(w, 0, M_PI, 1.2 * kSpeed),
            std::numeric_limits<double>::infinity());
  // At a hover it can.
  EXPECT_EQ(left(w, 0, M_PI, 0),
            -std::numeric_limits<double>::infinity());
}

TEST(BearingWatch, AGlanceShorterThanTheDwellIsNotALook) {
  WatchParams p;
  p.dwell_s = 0.2;
  BearingWatch w(kFov, p);
  w.record(0, 90 * kDeg);
  w.record(kSecond / 10, 0);  // away again after 0.1 s
  w.record(2 * kSecond / 10, 90 * kDeg);
  EXPECT_EQ(left(w, kSecond, 92.5 * kDeg),
            -std::numeric_limits<double>::infinity());
  w.record(3 * kSecond / 10, 90 * kDeg);
  w.record(4 * kSecond / 10, 90 * kDeg);  // 0.2 s in view without a break
  EXPECT_GT(left(w, kSecond, 92.5 * kDeg), 0);
}

TEST(BearingWatch, TheBearingWithTheLeastTimeLeftBelowTheLeadComesFirst) {
  WatchParams p;
  p.lead_s = 1.5;
  BearingWatch w(kFov, p);
  // A sweep right, ahead, left: the camera along -60, 0 and +60 degrees, each for 0.3 s.
  // Everything a 60-degree reach can bring into view is seen: out to 100 degrees either side.
  look(w, -60 * kDeg, 0, 0.3);
  look(w, 0, int64_t(0.4 * kSecond), 0.3);
  look(w, 60 * kDeg, int64_t(0.8 * kSecond), 0.3);
  const double reach = 60 * kDeg;
  // T(b) = 4.3 / (1 + cos b) - age. At 1.2 s the least is 1.575 s (-42.5 degrees, seen last at
  // 0.3 s): nothing under the lead.
  EXPECT_FALSE(need(w, int64_t(1.2 * kSecond), reach));
  // At 2 s -42.5 degrees has 0.775 s left, the bearing ahead (2.5 degrees, seen at 0.7 s) 0.851.
  const std::optional<WatchNeed> first = need(w, 2 * kSecond, reach);
  ASSERT_TRUE(first);
  EXPECT_NEAR(first->bearing, -42.5 * kDeg, 1e-9);
  EXPECT_NEAR(first->time_left_s, 4.3 / (1 + std::cos(42.5 * kDeg)) - 1.7, 1e-9);
}

TEST(BearingWatch, ALookTurnsNoFurtherThanTheReach) {
  BearingWatch w(kFov, WatchParams{});
  // The look centres the bearing, as far as the reach allows.
  EXPECT_NEAR(w.aim(90 * kDeg, 0, M_PI), 90 * kDeg, 1e-9);
  EXPECT_NEAR(w.aim(90 * kDeg, 0, 40 * kDeg), 40 * kDeg, 1e-9);
  EXPECT_NEAR(w.aim(-90 * kDeg, 10 * kDeg, 60 * kDeg), -50 * kDeg, 1e-9);
  EXPECT_NEAR(w.aim(170 * kDeg, -170 * kDeg, M_PI), 170 * kDeg, 1e-9);  // across pi
  // Bearings the reach cannot bring into view are not asked for: at a hover behind the drone.
  look(w, 0, 0, 0.5);
  const std::optional<WatchNeed> rear = w.most_urgent(at(kSecond, 0, 60 * kDeg));
  ASSERT_TRUE(rear);
  EXPECT_LE(std::abs(rear->bearing), (60 + 35) * kDeg);
  EXPECT_GT(std::abs(rear->bearing), 40 * kDeg);  // not seen by the look ahead
}

TEST(BearingWatch, ALookAsideMustFitBeforeTheWayAheadRunsOut) {
  BearingWatch w(kFov, WatchParams{});
  // Everything out to 100-110 degrees either side seen by 0.7 s, out to 70 again by 3.8 s, the
  // way ahead held since: at 4.5 s the bearings 72.5-92.5 degrees off are due, the nearer not.
  look(w, -60 * kDeg, 0, 0.3);
  look(w, 70 * kDeg, int64_t(0.4 * kSecond), 0.3);
  look(w, 0, int64_t(0.8 * kSecond), 2.2);
  look(w, -30 * kDeg, int64_t(3.1 * kSecond), 0.3);
  look(w, 30 * kDeg, int64_t(3.5 * kSecond), 0.3);
  look(w, 0, int64_t(3.9 * kSecond), 0.6);
  const int64_t now = int64_t(4.5 * kSecond);
  const double rate = 2.0, reach = 60 * kDeg;
  // A look there turns 60 degrees out and back at 2 rad/s and dwells 0.2 s: 1.25 s. At 1 m/s
  // the way ahead lasts 4.3 / 2 = 2.15 s: the look fits.
  const std::optional<WatchNeed> slow =
      w.most_urgent({now, 0, 0, reach, rate, 1.0, 1.0, kRange, kClearance});
  ASSERT_TRUE(slow);
  EXPECT_GE(std::abs(slow->bearing), 72.5 * kDeg - 1e-9);
  // At 2 m/s among neighbours at 2 m/s it lasts 4.3 / 4 = 1.08 s: no look that far; nearer
  // bearings, due sooner at that speed, still fit (42.5 degrees out and back: 0.94 s).
  const std::optional<WatchNeed> fast =
      w.most_urgent({now, 0, 0, reach, rate, 2.0, 2.0, kRange, kClearance});
  ASSERT_TRUE(fast);
  EXPECT_LT(std::abs(fast->bearing), 50 * kDeg);
  // Turning at any rate, the farthest due would come first.
  const std::optional<WatchNeed> instant =
      w.most_urgent({now, 0, 0, reach, 0, 2.0, 2.0, kRange, kClearance});
  ASSERT_TRUE(instant);
  EXPECT_GE(std::abs(instant->bearing), 72.5 * kDeg - 1e-9);
}

TEST(BearingWatch, RejectsBadParameters) {
  WatchParams p;
  EXPECT_THROW(BearingWatch(0, p), std::invalid_argument);
  EXPECT_THROW(BearingWatch(2 * M_PI, p), std::invalid_argument);
  p.bearings = 3;
  EXPECT_THROW(BearingWatch(kFov, p), std::invalid_argument);
  p = WatchParams{};
  p.lead_s = std::nan("");
  EXPECT_THROW(BearingWatch(kFov, p), std::invalid_argument);
}

}  // namespace
