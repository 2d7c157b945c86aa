// Analysis of a simulator run folder (result.json + run.lcmlog): CSV tables of the paths, the
// nearest neighbours, the observed floor cells (S_obs recomputed from the truth), the obstacles,
// the yaw planner's modes and the collisions, for plot_run.py and for anyone's own plots.
#pragma once

#include <cmath>
#include <cstdint>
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

// Mutual awareness: at the first time two drones come within kEncounterDistanceM of each other,
// whether each held a confirmed track (ACTIVE or UNSEEN) of the other. "Of the other" means its
// prediction as the planners make it (NeighbourPredictor, Eq. 12) lies within kTrackMatchM of the
// other's true position. The list read is the drone's latest D<id>/TRACKS on its bus (by the log
// time, when the planners had it); one whose states are older than kTrackListMaxAgeUs holds
// nothing (a tracker that stopped publishing sees nothing).
constexpr double kEncounterDistanceM = 1.5;  // about twice C_s: close enough to need avoiding
constexpr double kTrackMatchM = 0.5;         // well under the 1.5 m: a track of that drone, not another
constexpr int64_t kTrackListMaxAgeUs = 1000000;

enum class Awareness { mutual, one_sided, neither };
const char* to_string(Awareness awareness);  // "mutual", "one-sided", "neither"

// What one drone's tracker held of the other at an encounter.
struct Sighting {
  // From the nearest confirmed track's prediction to the other's true position; NaN when there
  // was no confirmed track (or no usable list).
  double error_m = NAN;
  bool unseen = false;  // that track was UNSEEN: coasting, not detected for more than t_hold
  bool saw() const { return error_m <= kTrackMatchM; }
};

struct Encounter {
  double t_s = 0;
  int id = 0, other_id = 0;  // id < other_id
  double distance_m = 0;
  Sighting by_id, by_other;  // id's track of other_id, other_id's of id
  Awareness awareness() const;
};

struct EncounterCounts {
  int mutual = 0, one_sided = 0, neither = 0;
  static EncounterCounts of(const std::vector<Encounter>& encounters);
  int total() const { return mutual + one_sided + neither; }
  void add(const Encounter& e);
  EncounterCounts& operator+=(const EncounterCounts& other);
};

struct EncounterReport {
  std::vector<Encounter> encounters;  // in time order
  // Whether any drone of the run logged TRACKS; without (the sharing baselines have no tracker)
  // every encounter reads "neither", which says nothing about awareness.
  bool tracks_logged = false;
};

struct AnalysisReport {
  std::vector<std::string> files;  // tables written, in order
  std::vector<DroneObserved> observed;
  EncounterReport encounters;
  // Where the log stops making sense ("" when it was read to a clean end): the tables then hold
  // what was read before it.
  std::string damage;
};

// Reads RUN_DIR/result.json, rebuilds its scenario, reads RUN_DIR/run.lcmlog and writes into the
// output folder: paths.csv, nearest.csv, observed.csv, observed_area.csv, obstacles.csv,
// yaw_modes.csv, collisions.csv, encounters.csv and analysis.json (the scenario facts the plots
// need). Throws AnalysisError on bad input.
AnalysisReport analyze_run(const std::string& run_dir, const AnalysisOptions& options = {});

// The encounters of RUN_DIR/run.lcmlog alone: no scenario, no tables. DAMAGE (if given) receives
// where a damaged log stops making sense ("" at a clean end); the encounters are those before it.
// Throws AnalysisError when the log cannot be opened or holds no WORLD/WORLD_TRUTH event.
EncounterReport encounters_of_run(const std::string& run_dir, std::string* damage = nullptr);

}  // namespace mpcde::analysis
