#include "mpcde/eval/log_replay.hpp"

#include "mpcde/tracker/tracker_module.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/logs/log_reader.hpp"
#include "mpcde/logs/truth_timeline.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/world_truth_t.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

namespace mpcde::tracker {
namespace {

namespace fs = std::filesystem;

using DroneState = logs::DroneTruth;
using Swarm = std::vector<DroneState>;
using logs::TruthTimeline;

const DroneState* find_drone(const Swarm& swarm, int id) {
  for (const DroneState& d : swarm) {
    if (d.id == id) return &d;
  }
  return nullptr;
}

struct Nearest {
  const DroneState* drone = nullptr;
  double distance_m = std::numeric_limits<double>::infinity();
};

// The drone nearest to POSITION other than OBSERVER, who cannot see itself.
Nearest nearest_drone(const Swarm& swarm, int observer, const Eigen::Vector3d& position) {
  Nearest nearest;
  for (const DroneState& d : swarm) {
    const double distance = (d.position - position).norm();
    if (d.id != observer && distance < nearest.distance_m) nearest = {&d, distance};
  }
  return nearest;
}

// The drone a track at POSITION follows, 0 if none: near it, and no other drone (the observer
// aside) so near that drone that a swap between the two could not be told.
int followed_drone(const Swarm& swarm, int observer, const Eigen::Vector3d& position) {
  const Nearest nearest = nearest_drone(swarm, observer, position);
  if (!nearest.drone || nearest.distance_m > kOnTargetM) return 0;
  for (const DroneState& d : swarm) {
    if (d.id == observer || d.id == nearest.drone->id) continue;
    if ((d.position - nearest.drone->position).norm() < kDronesApartM) return 0;
  }
  return nearest.drone->id;
}

// The observer of a "D<id>/DETECTIONS" channel (an id of at most 6 digits).
std::optional<int> detections_observer(const std::string& channel) {
  const std::size_t slash = channel.find('/');
  if (slash == std::string::npos || slash < 2 || slash > 7 || channel[0] != 'D') {
    return std::nullopt;
  }
  const std::string prefix = channel.substr(0, slash);
  if (!std::all_of(prefix.begin() + 1, prefix.end(),
                   [](unsigned char c) { return std::isdigit(c); }) ||
      logs::strip_prefix(channel, prefix) != std::string(channels::kDetections)) {
    return std::nullopt;
  }
  return std::stoi(prefix.substr(1));
}

struct LogContents {
  TruthTimeline truth;
  std::map<int, std::vector<std::vector<uint8_t>>> detections;  // observer -> encoded lists
  long bad_truth = 0;   // undecodable, not finite or not advancing in time
  std::string problem;  // the damage that ended reading, "" at a clean end
};

LogContents read_log(const std::string& path) {
  logs::LogReader reader(path);
  LogContents log;
  const std::string truth_channel = std::string("WORLD/") + channels::kWorldTruth;
  while (auto event = reader.next()) {
    if (event->channel == truth_channel) {
      world_truth_t msg;
      if (msg.decode(event->data.data(), 0, int(event->data.size())) < 0) {
        ++log.bad_truth;
        continue;
      }
      if (!log.truth.add(msg)) ++log.bad_truth;
    } else if (const std::optional<int> observer = detections_observer(event->channel)) {
      log.detections[*observer].push_back(std::move(event->data));
    }
  }
  log.problem = reader.problem();
  return log;
}

struct Sample {
  int64_t utime;
  Eigen::Vector3d position, velocity;
  bool updated;  // took a detection at this frame
};

struct TrackerRun {
  std::map<int, std::vector<Sample>> confirmed;  // track id -> its state at each frame
  long rejected = 0, dropped = 0;
};

// The tracker module as a drone runs it, fed LISTS on an in-process bus: its own decoding,
// input checks and association.
TrackerRun run_tracker(const std::vector<std::vector<uint8_t>>& lists, int observer,
                       const TrackerConfig& config) {
  Bus bus("memq://");
  TrackerModule module({bus, observer}, TrackerModule::Params::with(config));
  TrackerRun run;
  for (const std::vector<uint8_t>& bytes : lists) {
    const int64_t accepted = module.status().messages_received;
    bus.lcm().publish(channels::kDetections, bytes.data(), unsigned(bytes.size()));
    bus.drain();
    if (module.status().messages_received == accepted) continue;  // rejected: no frame
    for (const Track& t : module.tracker().tracks()) {
      if (!t.confirmed()) continue;
      const int64_t utime = module.tracker().utime();
      run.confirmed[t.id].push_back(
          {utime, t.filter.position(), t.filter.velocity(), t.last_seen_utime == utime});
    }
  }
  run.rejected = module.status().messages_rejected;
  run.dropped = module.status().warnings;
  return run;
}

// A track is scored at each frame against the drone it follows: the one it followed last (before
// it first follows one, the first it follows), while that drone is the nearest to it. A frame
// at which another drone is nearer (the track has lost its drone, or is being taken over) is
// counted as off, not scored: one take-over would otherwise outweigh every other error.
void score_tracks(const TrackerRun& run, const TruthTimeline& truth, int observer,
                  const std::vector<SpeedBin>& bins, const std::string& log, FilterScore& out) {
  for (const auto& [id, samples] : run.confirmed) {
    std::vector<std::optional<Swarm>> swarms;
    std::vector<int> followed;
    std::map<int, long> votes;
    for (const Sample& s : samples) {
      swarms.push_back(truth.at(s.utime));
      followed.push_back(swarms.back() ? followed_drone(*swarms.back(), observer, s.position) : 0);
      if (followed.back() != 0) ++votes[followed.back()];
    }
    TrackRecord record{log, observer, id, 0, long(samples.size()), 0};
    long most = 0;
    for (const auto& [drone, count] : votes) {
      if (count > most) {
        record.target = drone;
        most = count;
      }
    }
    if (record.target != 0) {
      std::vector<bool> in_bin(bins.size(), false);
      int reference = *std::find_if(followed.begin(), followed.end(), [](int d) { return d != 0; });
      for (std::size_t k = 0; k < samples.size(); ++k) {
        const bool switched = followed[k] != 0 && followed[k] != reference;
        if (followed[k] != 0) reference = followed[k];
        record.identity_switches += switched;
        const DroneState* drone = swarms[k] ? find_drone(*swarms[k], reference) : nullptr;
        if (!drone) continue;
        const bool on_drone =
            nearest_drone(*swarms[k], observer, samples[k].position).drone->id == reference;
        const double speed = drone->velocity.norm();
        for (std::size_t b = 0; b < bins.size(); ++b) {
          if (speed < bins[b].min_mps || speed >= bins[b].max_mps) continue;
          if (on_drone) {
            const Eigen::Vector3d position_error = samples[k].position - drone->position;
            const Eigen::Vector3d velocity_error = samples[k].velocity - drone->velocity;
            out.bins[b].errors.add(position_error, velocity_error);
            if (samples[k].updated) out.bins[b].updated_errors.add(position_error, velocity_error);
          } else {
            ++out.bins[b].off_samples;
          }
          out.bins[b].identity_switches += switched;
          in_bin[b] = true;
        }
      }
      for (std::size_t b = 0; b < bins.size(); ++b) out.bins[b].tracks += in_bin[b];
    }
    out.tracks.push_back(record);
  }
}

// The detections themselves against the nearest drone, for the noise the filters start from.
void score_detections(const std::vector<std::vector<uint8_t>>& lists, const TruthTimeline& truth,
                      int observer, const std::vector<SpeedBin>& bins, LogReplay& out) {
  for (const std::vector<uint8_t>& bytes : lists) {
    detection_list_t msg;
    if (msg.decode(bytes.data(), 0, int(bytes.size())) < 0) continue;  // the tracker rejects it
    const std::optional<Swarm> swarm = truth.at(msg.utime);
    if (!swarm) {
      ++out.lists_without_truth;
      continue;
    }
    for (const detection_t& d : msg.detections) {
      const Eigen::Map<const Eigen::Vector3d> position(d.position);
      if (!position.allFinite()) continue;  // the tracker drops it
      const Nearest nearest = nearest_drone(*swarm, observer, position);
      if (!nearest.drone || nearest.distance_m > kDetectionMatchM) {
        ++out.false_detections;
        continue;
      }
      const double speed = nearest.drone->velocity.norm();
      for (std::size_t b = 0; b < bins.size(); ++b) {
        if (speed >= bins[b].min_mps && speed < bins[b].max_mps) {
          out.detections[b].add(position - nearest.drone->position, Eigen::Vector3d::Zero());
        }
      }
    }
  }
}

}  // namespace

int FilterScore::false_tracks() const {
  return int(std::count_if(tracks.begin(), tracks.end(),
                           [](const TrackRecord& t) { return t.target == 0; }));
}

std::vector<std::string> find_run_logs(const std::vector<std::string>& paths) {
  std::vector<std::string> logs;
  std::set<fs::path> seen;  // overlapping arguments must not count a log twice
  for (const std::string& path : paths) {
    std::error_code error;
    const fs::file_status status = fs::status(path, error);
    if (!fs::exists(status)) throw std::runtime_error(path + ": no such file or directory");
    std::vector<std::string> found;
    if (fs::is_directory(status)) {
      for (const fs::directory_entry& entry :
           fs::recursive_directory_iterator(path, fs::directory_options::skip_permission_denied)) {
        if (entry.is_regular_file() && entry.path().filename() == "run.lcmlog") {
          found.push_back(entry.path().string());
        }
      }
      if (found.empty()) throw std::runtime_error(path + ": no run.lcmlog in it or below it");
      std::sort(found.begin(), found.end());
    } else {
      found.push_back(path);
    }
    for (const std::string& log : found) {
      if (seen.insert(fs::weakly_canonical(log)).second) logs.push_back(log);
    }
  }
  return logs;
}

LogReplay replay_logs(const std::vector<std::string>& logs,
                      const std::vector<TrackerConfig>& configs,
                      const std::vector<SpeedBin>& bins) {
  LogReplay out;
  out.filters.assign(configs.size(), FilterScore{std::vector<BinScore>(bins.size()), {}});
  out.detections.assign(bins.size(), ErrorAccumulator{});
  for (const std::string& path : logs) {
    const LogContents log = read_log(path);
    if (!log.problem.empty()) out.damaged.push_back(log.problem);
    if (log.bad_truth > 0) {
      out.damaged.push_back(
          path + ": " + std::to_string(log.bad_truth) + " WORLD/" + channels::kWorldTruth +
          " messages undecodable, not finite or not later than the one before, skipped");
    }
    if (log.detections.empty() || log.truth.empty()) {
      out.unscored.push_back(path + ": no " +
                             (log.detections.empty()
                                  ? std::string("D<id>/") + channels::kDetections
                                  : std::string("WORLD/") + channels::kWorldTruth));
      continue;
    }
    ++out.logs_scored;
    out.flight_s += log.truth.span_s();
    for (const auto& [observer, lists] : log.detections) {
      ++out.streams;
      out.detection_lists += long(lists.size());
      score_detections(lists, log.truth, observer, bins, out);
      for (std::size_t c = 0; c < configs.size(); ++c) {
        const TrackerRun run = run_tracker(lists, observer, configs[c]);
        if (c == 0) {  // the same input checks for every configuration
          out.lists_rejected += run.rejected;
          out.detections_dropped += run.dropped;
        }
        score_tracks(run, log.truth, observer, bins, path, out.filters[c]);
      }
    }
  }
  return out;
}

}  // namespace mpcde::tracker
