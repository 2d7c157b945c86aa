// Live mode of `mpcde run --realtime`: the swarm launcher. Brings up one procman deputy per drone
// (running that drone's modules as processes on its own udpm bus) and an lcm-logger per bus, runs
// the simulator paced to the wall clock, then stops everything.
#pragma once

#include "mpcde/sim/scenario.hpp"
#include "mpcde/sim/simulator.hpp"

#include <nlohmann/json.hpp>

namespace mpcde::sim {

nlohmann::json run_live(const Scenario& scenario, RunOptions options);

}  // namespace mpcde::sim
