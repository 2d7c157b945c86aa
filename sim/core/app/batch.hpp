// `mpcde batch SUITE.yaml`: runs a suite of scenario variants over seeds, each run its own
// `mpcde run` process, several at a time; resumes after an interruption (runs with a result are
// kept); writes one table per suite (CSV and Markdown) plus every run's row. The tables also
// count the drones' encounters from each run's log (`mpcde-log encounters`): how often two drones
// first within 1.5 m of each other both held a track of the other, and how often neither did.
//
// Suite format:
//   name: swarm_speed
//   scenario: ../scenarios/default.yaml     # relative to the suite file
//   seeds: {first: 1, count: 30}
//   variants:
//     - {name: mpcde_1.0, set: [vehicle.max_vel=1.0]}
//     - {name: scripted_1.0, set: [vehicle.max_vel=1.0, pilot=scripted]}
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace mpcde::sim {

struct SuiteVariant {
  std::string name;
  std::vector<std::string> overrides;
};

struct Suite {
  std::string name;
  std::string scenario_path;
  int first_seed = 1;
  int seed_count = 1;
  std::vector<SuiteVariant> variants;
};

// Throws ConfigError naming the file, line and key.
Suite load_suite(const std::string& path);

struct BatchOptions {
  std::string out_dir;   // default: out/<suite name>
  int cores = 2;         // runs at a time
  std::string mpcde_bin; // the `mpcde` executable that runs each scenario
  std::vector<std::string> variant_patterns;  // run only variants matching one (glob); all if empty
  std::vector<std::pair<int, int>> seed_ranges;  // run only seeds in one (first, last); all if empty
};

// TEXTS ("24-30", "13") as (first, last) ranges; throws std::invalid_argument naming the text
// that is malformed or outside SUITE's seeds.
std::vector<std::pair<int, int>> parse_seed_ranges(const std::vector<std::string>& texts, const Suite& suite);

// Runs what is missing, then writes OUT/table.csv, OUT/table.md and OUT/runs.csv.
// Returns the number of runs that failed to produce a result.
int run_batch(const Suite& suite, const BatchOptions& options);

}  // namespace mpcde::sim
