// Analysis of a simulator run folder (result.json + run.lcmlog): CSV tables of the paths, the
// nearest neighbours, the observed floor cells (S_obs recomputed from the truth), the obstacles,
// the yaw planner's modes and the collisions, for plot_run.py and for anyone's own plots.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace mpcde::analysis {

// Bad input (missing or malformed result.json, a scenario that cannot be rebuilt or does not
// match the log, an unwritable output folder): the message names the file and what is wrong.
class AnalysisError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AnalysisOptions {
  std::string out_dir;        // where the tables go ("" = the run folder)
  std::string scenario_file;  // instead of result.json's scenario_file ("" = that one)
};

struct DroneObserved {
  int id = 0;
  int cells = 0;
  double area_m2 = 0;         // recomputed from the log's truth
  double result_area_m2 = 0;  // result.json's observed_area_m2
};

struct AnalysisReport {
  std::vector<std::string> files;  // tables written, in order
  std::vector<DroneObserved> observed;
  // Where the log stops making sense ("" when it was read to a clean end): the tables then hold
  // what was read before it.
  std::string damage;
};

// Reads RUN_DIR/result.json, rebuilds its scenario, reads RUN_DIR/run.lcmlog and writes into the
// output folder: paths.csv, nearest.csv, observed.csv, observed_area.csv, obstacles.csv,
// yaw_modes.csv, collisions.csv and analysis.json (the scenario facts the plots need).
// Throws AnalysisError on bad input.
AnalysisReport analyze_run(const std::string& run_dir, const AnalysisOptions& options = {});

}  // namespace mpcde::analysis
