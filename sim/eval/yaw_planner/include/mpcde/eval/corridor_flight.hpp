// The yaw planner in the loop on a simulated flight, for the evaluation and the tests: the
// simulator's depth camera, the depth mapper's algorithm and the planner, the camera's yaw
// following the plan as the flight bridge samples it (perfect odometry and yaw tracking). A
// straight 1 m/s flight along y = 0 at 1.2 m, first through a clearing (pillars only beyond
// 3.5 m of the path), then through a forest corridor (pillars down to 0.9 m of it), in the
// paper's medium forest.
#pragma once

#include "mpcde/yaw_planner/yaw_planner.hpp"

#include "mpcde/sim/world.hpp"

#include <cstdint>
#include <limits>
#include <map>

namespace mpcde::yaw_planner {

struct CorridorCourse {
  double start_x = -6, narrow_from_x = 1, end_x = 6;  // m
  double clearing_half_width_m = 3.5, corridor_half_width_m = 0.9;
};

sim::World corridor_world(const CorridorCourse& course, uint64_t seed);

// What happened while the drone was in one part of the course.
struct FlightPart {
  int cycles = 0;
  std::map<Mode, int> modes;
  double mean_heading_offset_rad = 0;  // |yaw - heading| (the heading is +x)
  // After the first 2 s, while the camera has not yet seen where the flight started: the least
  // safe time tau_s met, and the planning cycles with under 1 s of confirmed path ahead.
  double least_safe_time_s = std::numeric_limits<double>::infinity();
  int short_safe_time_cycles = 0;

  double share(Mode mode) const;
};

struct FlightResult {
  double observed_m2 = 0;  // the simulator's S_obs
  FlightPart clearing, corridor;
};

FlightResult fly_corridor(const CorridorCourse& course, const sim::World& world,
                          const PlannerParams& params);

}  // namespace mpcde::yaw_planner
