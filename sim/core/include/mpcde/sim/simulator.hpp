// The simulator: plays the physical world for every drone. It alone knows the truth and alone
// opens every drone's bus (plus the world bus); each drone's modules see only their own bus.
//
// Batch mode (default): every drone's modules are hosted in this process, each drone on a memq
// bus of its own, stepped in lock-step with simulated time; deterministic for a scenario and seed.
// Live mode: per-drone udpm buses, paced to the wall clock, modules as separate processes.
#pragma once

#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/sim/scenario.hpp"

#include <nlohmann/json.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace mpcde::sim {

// Where a run is, for a progress line.
struct RunProgress {
  double sim_time_s = 0;
  int drones_arrived = 0;
  int drones = 0;
};

struct RunOptions {
  std::string out_dir;                 // result.json and run.lcmlog go here (created)
  bool realtime = false;               // live mode: udpm buses, wall-clock pacing, no hosted modules
  BusLayout layout;                    // live mode bus addresses
  std::size_t threads = 0;             // that render and step the drones; 0: one per core
  std::function<void(const RunProgress&)> progress;  // called about once per simulated second
  // Batch mode: modules to host on each drone's bus beside the pilot's stack (a user's own
  // module under trial, an instrument for a test).
  std::function<std::vector<std::unique_ptr<Module>>(Bus& bus, int drone_id)> extra_modules;
};

class Simulator {
 public:
  Simulator(Scenario scenario, RunOptions options);
  ~Simulator();
  // Runs the scenario to its end; writes and returns result.json's content.
  nlohmann::json run();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mpcde::sim
