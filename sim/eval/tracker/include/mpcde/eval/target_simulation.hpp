// Target motions and a detector model for evaluating and testing the tracker offline: simulated
// manoeuvring targets, the real EuRoC flight, crossing pairs, detections with range-dependent
// noise, random misses and occlusion gaps, and false detections. Seeded and deterministic.
#pragma once

#include "mpcde/tracker/neighbour_tracker.hpp"

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace mpcde::tracker {

struct TruthSample {
  double t;                  // s
  Eigen::Vector3d position;  // m
  Eigen::Vector3d velocity;  // m/s
};
using Trajectory = std::vector<TruthSample>;

// Segments of random duration, each with a random speed, turn rate and climb rate that the
// target reaches with a first-order response: turns, accelerations and brakes.
struct ManoeuvreProfile {
  double min_speed_mps;
  double max_speed_mps;
  double max_turn_rate_rad_s;
  double max_climb_rate_mps;
  double min_segment_s = 1.5;
  double max_segment_s = 4.0;
  double response_time_s = 0.4;
};

// A flight of DURATION_S sampled at RATE_HZ.
Trajectory manoeuvring_target(const ManoeuvreProfile& profile, double duration_s, double rate_hz,
                              uint64_t seed);
// The EuRoC ground-truth CSV (timestamp ns, p xyz, q wxyz, v xyz, ...) resampled at RATE_HZ, time
// from its first row. Throws std::runtime_error if the file cannot be read or parsed.
Trajectory load_euroc_groundtruth(const std::string& path, double rate_hz);

// Observer-to-target range over time: a slow sweep between 2 and 5 m.
double observer_range_m(double t);

struct DetectorModel {
  double rate_hz = 25;            // the paper's detector rate
  double base_std_m = 0.05;       // per-axis position noise at zero range...
  double std_per_range = 0.02;    // ...plus this many metres per metre of range
  double miss_probability = 0.2;  // independent misses
  double gap_rate_hz = 0.2;       // occlusion gaps start this often on average...
  double gap_s = 0.3;             // ...and last this long
};

// Detections of one target, frame after frame.
class SimulatedDetector {
 public:
  SimulatedDetector(const DetectorModel& model, uint64_t seed);
  // The detection of TRUTH at RANGE_M in this frame, or nothing when missed or occluded.
  std::optional<Measurement> detect(const TruthSample& truth, double range_m);

 private:
  DetectorModel model_;
  std::mt19937_64 rng_;
  double gap_until_s_ = -1;
};

// False detections scattered uniformly over a 10 x 10 x 3 m room, Poisson-many per frame.
class ClutterSource {
 public:
  ClutterSource(double mean_per_frame, uint64_t seed);
  std::vector<Measurement> frame();

 private:
  double mean_per_frame_;
  std::mt19937_64 rng_;
};

// A target flying a straight line at constant velocity.
struct StraightFlight {
  Eigen::Vector3d start, velocity;
  TruthSample at(double t) const { return {t, start + velocity * t, velocity}; }
};

struct Crossing {
  std::string name;
  StraightFlight a, b;
};

// Two drones crossing as drones fly them, closest at t = 3 s and never closer than the swarm
// clearance C_s = 0.7 m: at right angles, head on, at a shallow angle, passing above each other.
std::vector<Crossing> crossing_scenarios();

struct CrossingOutcome {
  // The first thing that went wrong, "" if nothing: a track following one target took over the
  // other, a target lost and tracked under a new id, or a confirmed track that never followed a
  // target (clutter).
  std::string problem;
};

// Tracks CROSSING for 6 s: both targets seen through DETECTOR at 3 m range (per-axis noise 0.11 m
// by default), plus CLUTTER_PER_FRAME false detections, in shuffled order.
CrossingOutcome track_crossing(const Crossing& crossing, const TrackerConfig& config,
                               const DetectorModel& detector, double clutter_per_frame,
                               uint64_t seed);

}  // namespace mpcde::tracker
