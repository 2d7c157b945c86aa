#include "mpcde/eval/target_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace mpcde::tracker {
namespace {

constexpr double kIntegrationStepS = 1e-3;
constexpr double kMinAltitudeM = 0.5, kMaxAltitudeM = 3.5;

}  // namespace

Trajectory manoeuvring_target(const ManoeuvreProfile& profile, double duration_s, double rate_hz,
                              uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) {
    return std::uniform_real_distribution<>(lo, hi)(rng);
  };

  Eigen::Vector3d position(0, 0, 1.5);
  double heading = 0, speed = 0.5 * (profile.min_speed_mps + profile.max_speed_mps);
  double turn_rate = 0, climb_rate = 0;
  double speed_goal = speed, turn_goal = 0, climb_goal = 0, segment_end = 0;
  const double blend = kIntegrationStepS / profile.response_time_s;

  Trajectory out;
  double next_sample = 0;
  const long steps = long(std::ceil(duration_s / kIntegrationStepS));
  for (long k = 0; k <= steps; ++k) {
    const double t = k * kIntegrationStepS;
    if (t >= segment_end) {
      segment_end = t + uniform(profile.min_segment_s, profile.max_segment_s);
      speed_goal = uniform(profile.min_speed_mps, profile.max_speed_mps);
      turn_goal = uniform(-profile.max_turn_rate_rad_s, profile.max_turn_rate_rad_s);
      climb_goal = uniform(-profile.max_climb_rate_mps, profile.max_climb_rate_mps);
    }
    // Stay within a room's height: climb back towards the band.
    if (position.z() < kMinAltitudeM) climb_goal = std::abs(climb_goal);
    if (position.z() > kMaxAltitudeM) climb_goal = -std::abs(climb_goal);
    speed += (speed_goal - speed) * blend;
    turn_rate += (turn_goal - turn_rate) * blend;
    climb_rate += (climb_goal - climb_rate) * blend;
    heading += turn_rate * kIntegrationStepS;
    const Eigen::Vector3d velocity(speed * std::cos(heading), speed * std::sin(heading),
                                   climb_rate);
    if (t >= next_sample - 1e-9) {
      out.push_back({t, position, velocity});
      next_sample += 1.0 / rate_hz;
    }
    position += velocity * kIntegrationStepS;
  }
  return out;
}

Trajectory load_euroc_groundtruth(const std::string& path, double rate_hz) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  Trajectory out;
  std::string line;
  int line_number = 0;
  std::optional<int64_t> first_ns;
  double next_sample = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string field;
    std::vector<double> values;
    int64_t stamp_ns = 0;
    for (int column = 0; std::getline(fields, field, ','); ++column) {
      try {
        if (column == 0) {
          stamp_ns = std::stoll(field);
        } else {
          values.push_back(std::stod(field));
        }
      } catch (const std::exception&) {
        throw std::runtime_error(path + ":" + std::to_string(line_number) + ": not a number");
      }
    }
    if (values.size() < 10) {
      throw std::runtime_error(path + ":" + std::to_string(line_number) + ": too few columns");
    }
    if (!first_ns) first_ns = stamp_ns;
    const double t = double(stamp_ns - *first_ns) * 1e-9;
    if (t < next_sample - 1e-6) continue;
    // Columns after the stamp: p xyz (0-2), q wxyz (3-6), v xyz (7-9).
    out.push_back({t, Eigen::Vector3d(values[0], values[1], values[2]),
                   Eigen::Vector3d(values[7], values[8], values[9])});
    next_sample += 1.0 / rate_hz;
  }
  if (out.empty()) throw std::runtime_error(path + ": no samples");
  return out;
}

double observer_range_m(double t) { return 3.5 + 1.5 * std::sin(2 * M_PI * t / 17.0); }

SimulatedDetector::SimulatedDetector(const DetectorModel& model, uint64_t seed)
    : model_(model), rng_(seed) {}

std::optional<Measurement> SimulatedDetector::detect(const TruthSample& truth, double range_m) {
  std::uniform_real_distribution<> unit(0, 1);
  if (truth.t < gap_until_s_) return std::nullopt;
  if (unit(rng_) < model_.gap_rate_hz / model_.rate_hz) {
    gap_until_s_ = truth.t + model_.gap_s;
    return std::nullopt;
  }
  if (unit(rng_) < model_.miss_probability) return std::nullopt;
  const double std_m = model_.base_std_m + model_.std_per_range * range_m;
  std::normal_distribution<> noise(0, std_m);
  const Eigen::Vector3d error(noise(rng_), noise(rng_), noise(rng_));
  return Measurement{truth.position + error, Eigen::Matrix3d::Identity() * std_m * std_m};
}

ClutterSource::ClutterSource(double mean_per_frame, uint64_t seed)
    : mean_per_frame_(mean_per_frame), rng_(seed) {}

std::vector<Measurement> ClutterSource::frame() {
  constexpr double kStdM = 0.11;  // reported like a detection at 3 m
  std::uniform_real_distribution<> horizontal(-5, 5), vertical(0, 3);
  std::vector<Measurement> out;
  for (int c = std::poisson_distribution<>(mean_per_frame_)(rng_); c > 0; --c) {
    out.push_back({Eigen::Vector3d(horizontal(rng_), horizontal(rng_), vertical(rng_)),
                   Eigen::Matrix3d::Identity() * kStdM * kStdM});
  }
  return out;
}

std::vector<Crossing> crossing_scenarios() {
  return {{"right angle, one above", {{-3, 0, 1.15}, {1, 0, 0}}, {{0, -3, 1.85}, {0, 1, 0}}},
          {"head on, side by side",
           {{-4.5, -0.35, 1.5}, {1.5, 0, 0}},
           {{4.5, 0.35, 1.5}, {-1.5, 0, 0}}},
          {"shallow angle, one above",
           {{-6, -0.6, 1.15}, {2, 0.2, 0}},
           {{-6, 0.6, 1.85}, {2, -0.2, 0}}},
          {"head on, one above", {{-3, 0, 1.15}, {1, 0, 0}}, {{3, 0, 1.85}, {-1, 0, 0}}}};
}

CrossingOutcome track_crossing(const Crossing& crossing, const TrackerConfig& config,
                               const DetectorModel& detector, double clutter_per_frame,
                               uint64_t seed) {
  constexpr double kRangeM = 3, kDurationS = 6;
  // A track follows a target while within this of it, with the other target this far away.
  constexpr double kOnTargetM = 0.5, kTargetsApartM = 0.8;
  const int64_t frame_us = int64_t(1e6 / detector.rate_hz);
  NeighbourTracker tracker(config);
  SimulatedDetector detect_a(detector, seed), detect_b(detector, seed + 1000);
  ClutterSource clutter(clutter_per_frame, seed + 2000);
  std::mt19937_64 order(seed + 3000);
  std::map<int, char> follows;  // confirmed track id -> target
  std::set<int> confirmed;
  for (int64_t utime = 0; utime <= int64_t(kDurationS * 1e6); utime += frame_us) {
    const double t = utime * 1e-6;
    const TruthSample a = crossing.a.at(t), b = crossing.b.at(t);
    std::vector<Measurement> frame = clutter.frame();
    if (auto m = detect_a.detect(a, kRangeM)) frame.push_back(*m);
    if (auto m = detect_b.detect(b, kRangeM)) frame.push_back(*m);
    std::shuffle(frame.begin(), frame.end(), order);
    tracker.update(utime, frame);
    for (const Track& track : tracker.tracks()) {
      if (!track.confirmed()) continue;
      confirmed.insert(track.id);
      const double to_a = (track.filter.position() - a.position).norm();
      const double to_b = (track.filter.position() - b.position).norm();
      if (std::min(to_a, to_b) > kOnTargetM || (a.position - b.position).norm() < kTargetsApartM) {
        continue;
      }
      const char target = to_a < to_b ? 'a' : 'b';
      if (follows.emplace(track.id, target).first->second != target) {
        return {"track " + std::to_string(track.id) +
                " swapped targets at t = " + std::to_string(t) + " s"};
      }
    }
  }
  for (int id : confirmed) {
    if (!follows.count(id)) {
      return {"confirmed track " + std::to_string(id) + " followed no target"};
    }
  }
  if (follows.size() != 2) return {"a target was lost and tracked under a new id"};
  return {""};
}

}  // namespace mpcde::tracker
