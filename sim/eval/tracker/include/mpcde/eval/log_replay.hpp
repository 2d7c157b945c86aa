// The tracker on the real detector's output: replays each drone's DETECTIONS from simulator logs
// (run.lcmlog) through the tracker module offline, once per filter configuration, and scores the
// confirmed tracks against the simulator's truth (WORLD/WORLD_TRUTH) by the target's true speed.
#pragma once

#include "mpcde/tracker/neighbour_tracker.hpp"
#include "mpcde/eval/rmse.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace mpcde::tracker {

// A track follows a drone at a frame when it is this close to it, with every other drone (the
// observer aside) at least kDronesApartM from that drone: the crossing evaluation's rule.
inline constexpr double kOnTargetM = 0.5;
inline constexpr double kDronesApartM = 0.8;
// A detection farther than this from every other drone is counted as false, not scored.
inline constexpr double kDetectionMatchM = 1.0;

// The logs named by PATHS: a file is a log; a directory is searched recursively for files named
// run.lcmlog, in sorted order. Throws std::runtime_error naming a path that does not exist or a
// directory without any run.lcmlog.
std::vector<std::string> find_run_logs(const std::vector<std::string>& paths);

struct SpeedBin {
  std::string name;
  double min_mps, max_mps;  // the target's true speed at the frame is in [min, max)
};

struct BinScore {
  ErrorAccumulator errors;          // at every frame of a confirmed track, coasting included
  ErrorAccumulator updated_errors;  // at the frames where the track took a detection
  long off_samples = 0;       // frames at which another drone was nearer to the track: not scored
  int tracks = 0;             // confirmed tracks with a sample in the bin
  int identity_switches = 0;  // a track that followed one drone now follows another
};

// One confirmed track over its life.
struct TrackRecord {
  std::string log;
  int observer = 0;  // the drone whose tracker it is
  int id = 0;        // the tracker's id
  int target = 0;    // the drone it followed most often; 0: none (a false track)
  long samples = 0;  // detector frames at which it was confirmed
  int identity_switches = 0;
};

struct FilterScore {
  std::vector<BinScore> bins;  // one per SpeedBin
  std::vector<TrackRecord> tracks;
  int false_tracks() const;  // confirmed tracks that never followed a drone (not scored)
};

struct LogReplay {
  std::vector<FilterScore> filters;  // one per configuration
  // The detector itself: position errors of the detections (velocity error 0), per SpeedBin.
  std::vector<ErrorAccumulator> detections;
  long false_detections = 0;  // farther than kDetectionMatchM from every other drone
  int logs_scored = 0, streams = 0;
  long detection_lists = 0;
  long lists_without_truth = 0;  // outside the truth's time span: replayed, not scored
  long lists_rejected = 0, detections_dropped = 0;  // by the tracker module, as bad input
  double flight_s = 0;                              // the truth's time span, summed over logs
  std::vector<std::string> damaged;   // what was wrong and where; the events before it are used
  std::vector<std::string> unscored;  // logs without detections or without truth, and why
};

// Replays every log in LOGS with each of CONFIGS. A damaged log contributes what was read before
// the damage and is listed in `damaged`. Throws std::runtime_error if a log cannot be opened.
LogReplay replay_logs(const std::vector<std::string>& logs,
                      const std::vector<TrackerConfig>& configs, const std::vector<SpeedBin>& bins);

}  // namespace mpcde::tracker
