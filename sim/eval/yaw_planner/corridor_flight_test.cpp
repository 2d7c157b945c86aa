// The planner in the loop on the simulated corridor flight (corridor_flight.hpp): what the
// simulator experiment of the issue is to show, on one forest.
#include "mpcde/eval/corridor_flight.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mpcde::yaw_planner;

TEST(CorridorFlight, ExploresWhereItIsSafeAndTurnsBackWhereClearanceShrinks) {
  const CorridorCourse course;
  const mpcde::sim::World world = corridor_world(course, 1);
  auto fly = [&](PlannerKind kind) {
    PlannerParams params;
    params.rules.kind = kind;
    return fly_corridor(course, world, params);
  };
  const FlightResult heading = fly(PlannerKind::kHeading);
  const FlightResult mpcde = fly(PlannerKind::kMpcde);
  const FlightResult zhou = fly(PlannerKind::kZhou);

  // The camera sweeps in the clearing and sees more than one locked to the heading.
  EXPECT_GT(mpcde.observed_m2, 1.2 * heading.observed_m2);
  EXPECT_GT(mpcde.clearing.share(Mode::kExploring), 0.3);
  EXPECT_GT(mpcde.clearing.mean_heading_offset_rad, 20 * M_PI / 180);
  // Where the forest closes in, it looks where it goes.
  EXPECT_LT(mpcde.corridor.mean_heading_offset_rad, 0.5 * mpcde.clearing.mean_heading_offset_rad);
  // Never at the cost of flying into unseen space: at least 1 s of confirmed path ahead all the
  // way, as with the heading-locked camera, where information gain alone lets it run out.
  EXPECT_EQ(heading.clearing.short_safe_time_cycles + heading.corridor.short_safe_time_cycles, 0);
  EXPECT_EQ(mpcde.clearing.short_safe_time_cycles + mpcde.corridor.short_safe_time_cycles, 0);
  EXPECT_GT(zhou.clearing.short_safe_time_cycles + zhou.corridor.short_safe_time_cycles, 0);
}
