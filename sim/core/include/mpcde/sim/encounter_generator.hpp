// Families of encounters that nobody tuned the method on: each writes an ordinary scenario file
// whose layout is drawn from the family's ranges by a seed, the same on every machine.
//   crossing    2-3 drones whose straight paths cross at 0-180 degrees, each at the crossing
//               within +-1 s of the first
//   converging  2-3 drones abreast or staggered, 1.5-4 m apart, facing the same way, with goals
//               that swap their sides (each starts outside the others' fields of view)
//   overtaking  a drone behind a slower one on (nearly) the same line, with a goal beyond it
//   corridor    head-on in a walled corridor 2.5-4 m wide (a third drone behind one of them
//               in a third of the seeds)
//   circle      4-10 drones swapping antipodal points of a circle
//   random      2-8 drones, starts and goals on the edge of a square forest region
// The forest cycles with the seed through none, sparse, medium and dense (seed 1: none), so
// every ten seeds cover each at least twice; the corridor's forest stands outside its walls.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace mpcde::sim {

// The family names, in the order of the list above.
const std::vector<std::string>& encounter_families();
// The same, as "crossing, converging, ..." for messages.
std::string encounter_family_list();

// The scenario of FAMILY drawn from SEED, as YAML text that load_scenario reads: every drone
// flies at MAX_VEL_MPS but the overtaken (slower) one; the time limit is 2.5 times the slowest
// drone's straight flight plus 10 s. The layout's draws do not depend on the speed, only the
// crossing's timing offsets (drawn in seconds) do. Throws std::invalid_argument on an unknown
// family or a speed that is not positive and finite.
std::string generate_encounter(const std::string& family, uint64_t seed, double max_vel_mps);

}  // namespace mpcde::sim
