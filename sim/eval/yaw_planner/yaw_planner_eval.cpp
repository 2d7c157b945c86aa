// The planners side by side on the simulated corridor flight (corridor_flight.hpp), three
// forests: the observed area S_obs, the share of each mode, the camera's mean offset from the
// heading and the confirmed path ahead (tau_s), in the clearing and in the corridor.
#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/eval/corridor_flight.hpp"

#include <cmath>
#include <cstdio>
#include <utility>

using namespace mpcde::yaw_planner;

namespace {

void print_part(const char* name, const FlightPart& p) {
  std::printf(
      "  %-9s tracking %3.0f%%  exploring %3.0f%%  |yaw - heading| %3.0f deg  "
      "tau_s min %.1f s, under 1 s in %d of %d cycles\n",
      name, 100 * p.share(Mode::kTracking), 100 * p.share(Mode::kExploring),
      p.mean_heading_offset_rad * 180 / M_PI, p.least_safe_time_s, p.short_safe_time_cycles,
      p.cycles);
}

}  // namespace

int main(int, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  const CorridorCourse course;
  const std::pair<const char*, PlannerKind> planners[] = {{"heading", PlannerKind::kHeading},
                                                          {"mpcde", PlannerKind::kMpcde},
                                                          {"zhou", PlannerKind::kZhou}};
  for (uint64_t seed : {1, 2, 3}) {
    const mpcde::sim::World world = corridor_world(course, seed);
    std::printf("forest %llu (%zu pillars)\n", (unsigned long long)seed, world.obstacles().size());
    for (const auto& [name, kind] : planners) {
      PlannerParams params;
      params.rules.kind = kind;
      const FlightResult r = fly_corridor(course, world, params);
      std::printf(" %-8s S_obs %6.1f m^2\n", name, r.observed_m2);
      print_part("clearing", r.clearing);
      print_part("corridor", r.corridor);
    }
  }
}
