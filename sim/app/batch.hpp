// `mpcde batch SUITE.yaml`: runs a suite of scenario variants over seeds, each run its own
// `mpcde run` process, several at a time; resumes after an interruption (a run whose folder holds
// a result of the same seed, overrides and generated scenario is kept; one of other inputs is run
// again); each run dies with the batch (child_process.hpp); writes one table per suite (CSV and Markdown) plus every run's row. The tables also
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
//
// A suite of generated encounters names families instead of a scenario; each variant then gives
// the speed limit the scenarios are generated at, and runs every family, as `VARIANT/FAMILY`
// with its own row in the tables and a `VARIANT/all` row over its families. Each run's scenario
// is generated into its folder (`scenario.yaml`) from the family and the seed:
//   name: generalisation
//   families: [crossing, converging]          # mpcde generate --list
//   seeds: {first: 1, count: 30}
//   variants:
//     - {name: mpcde_v1.0, max_vel: 1.0}
//     - {name: noyaw_v1.0, max_vel: 1.0, set: [modules.yaw_planner.planner=heading]}
//
// Shards: `--shard I/N` runs every N-th run of the selection (the suite's runs in order, seed by
// seed, that --variant and --seeds leave), from the I-th on, so N batches with the same
// selection share a suite without overlap, into one folder (a shared file system) or each into
// its own; `--merge DIR` then copies the runs of other folders into OUT (a DIR that does not exist
// is skipped with a note), and `--tables-only` writes the tables from what OUT holds without
// running anything.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace mpcde::sim {

struct SuiteVariant {
  std::string name;                    // VARIANT, or VARIANT/FAMILY in a suite of families
  std::vector<std::string> overrides;
  std::string family;                  // the generated family ("": the suite's scenario)
  double max_vel_mps = 0;              // m/s, the family's scenarios are generated at
};

struct Suite {
  std::string name;
  std::string scenario_path;           // "" in a suite of families
  std::vector<std::string> families;   // in the order the suite names them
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
  int shard_index = 1;   // run the selection's runs whose place (from 0) is shard_index - 1 mod
  int shard_count = 1;   // shard_count
  std::vector<std::string> merge_dirs;  // batch folders whose runs are copied into out first
  bool tables_only = false;             // run nothing: only the tables
};

// "I/N" (1 <= I <= N) as (I, N); throws std::invalid_argument naming the text.
std::pair<int, int> parse_shard(const std::string& text);

// TEXTS ("24-30", "13") as (first, last) ranges; throws std::invalid_argument naming the text
// that is malformed or outside SUITE's seeds.
std::vector<std::pair<int, int>> parse_seed_ranges(const std::vector<std::string>& texts, const Suite& suite);

// Copies the runs of the merge folders that OUT lacks, runs what is missing of this shard of the
// selection (nothing if tables_only), then writes OUT/table.csv, OUT/table.md and OUT/runs.csv
// (each replaced whole: shards finishing together in one folder leave one shard's whole tables,
// which the last to finish, or a --tables-only, makes complete).
// Returns the number of runs that failed to produce a result, with tables_only the number of
// runs of the selection that have none. Throws std::filesystem_error or std::runtime_error on a
// folder that cannot be read or written.
int run_batch(const Suite& suite, const BatchOptions& options);

}  // namespace mpcde::sim
