#include "mpcde/procman/backoff.hpp"

#include <gtest/gtest.h>

using mpcde::procman::Backoff;

TEST(procman_backoff, GrowsByTheFactorUpToTheCap) {
  Backoff backoff({0.5, 3.0, 2.0});
  for (const double expected : {0.5, 1.0, 2.0, 3.0, 3.0}) EXPECT_DOUBLE_EQ(backoff.next_delay(0.1), expected);
}

TEST(procman_backoff, AStableRunStartsANewSeries) {
  Backoff backoff({0.2, 30.0, 3.0});
  EXPECT_DOUBLE_EQ(backoff.next_delay(1.0), 0.2);
  EXPECT_DOUBLE_EQ(backoff.next_delay(Backoff::kStableRunS), 0.6) << "exactly the threshold is not stable";
  EXPECT_DOUBLE_EQ(backoff.next_delay(Backoff::kStableRunS + 0.1), 0.2);
  EXPECT_DOUBLE_EQ(backoff.next_delay(0.0), 0.6);
}

TEST(procman_backoff, ResetForgetsEarlierCrashes) {
  Backoff backoff;  // 0.5 s, x2, at most 30 s
  backoff.next_delay(0.0);
  backoff.next_delay(0.0);
  backoff.reset();
  EXPECT_DOUBLE_EQ(backoff.next_delay(0.0), 0.5);
}

TEST(procman_backoff, FactorOneKeepsTheWaitConstant) {
  Backoff backoff({1.5, 30.0, 1.0});
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(backoff.next_delay(0.0), 1.5);
}
