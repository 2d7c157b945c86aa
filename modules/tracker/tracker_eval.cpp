// mpcde-tracker-eval: the AKF-versus-KF comparison (paper Sec. V) as one deterministic command.
// Every filter sees the same detections of each scenario and runs as the tracker runs it: only
// detections inside the chi-square gate update it, and it restarts after t_drop without one.
#include "target_simulation.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <set>
#include <sstream>

namespace {

using namespace mpcde::tracker;

constexpr double kWarmupS = 1.0;  // errors are scored after the first second
// The fixed-Q candidates of the KF baseline, m^2/s^3 (a 1-2-5 series).
const std::vector<double> kSpectralDensities = {0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1,
                                                2,    5,    10,   20,  50,  100};

struct Frame {
  TruthSample truth;
  std::optional<Measurement> detection;
};

struct Scenario {
  std::string name;
  std::string paper_position, paper_velocity;  // the paper's KF -> AKF, where it reports one
  std::vector<std::vector<Frame>> runs;
};

struct Score {
  double position_rmse = 0, velocity_rmse = 0;
  int gated_out = 0, restarts = 0;
};
using Scores = std::vector<Score>;  // one per scenario

std::vector<Frame> observe(const Trajectory& truth, const DetectorModel& model, uint64_t seed) {
  SimulatedDetector detector(model, seed);
  std::vector<Frame> frames;
  for (const TruthSample& s : truth) {
    frames.push_back({s, detector.detect(s, observer_range_m(s.t))});
  }
  return frames;
}

Score score(const Scenario& scenario, const TrackerConfig& config) {
  double position_se = 0, velocity_se = 0;
  long scored = 0;
  Score result;
  for (const std::vector<Frame>& frames : scenario.runs) {
    std::optional<ConstantVelocityFilter> filter;
    double filter_t = 0, last_update_t = 0;
    for (const Frame& f : frames) {
      if (filter) filter->predict(f.truth.t - filter_t);
      filter_t = f.truth.t;
      if (f.detection) {
        const Measurement& m = *f.detection;
        if (!filter) {
          filter.emplace(m.position, m.covariance, config.initial_speed_std_mps, config.filter);
          last_update_t = f.truth.t;
        } else if (filter->innovation(m.position, m.covariance).squared_mahalanobis <=
                   config.gate_chi2) {
          filter->update(m.position, m.covariance);
          last_update_t = f.truth.t;
        } else {
          ++result.gated_out;
        }
      }
      if (filter && f.truth.t - last_update_t > config.drop_s) {
        filter.reset();  // pruned; the next detection starts a new track
        ++result.restarts;
      }
      if (!filter || f.truth.t < kWarmupS) continue;
      position_se += (filter->position() - f.truth.position).squaredNorm();
      velocity_se += (filter->velocity() - f.truth.velocity).squaredNorm();
      ++scored;
    }
  }
  result.position_rmse = std::sqrt(position_se / double(scored));
  result.velocity_rmse = std::sqrt(velocity_se / double(scored));
  return result;
}

Scores score_all(const std::vector<Scenario>& scenarios, const TrackerConfig& config) {
  Scores scores;
  for (const Scenario& s : scenarios) scores.push_back(score(s, config));
  return scores;
}

// Scale-free figure of merit: the geometric mean of position and velocity RMSE over SCORES.
double geometric_mean(const Scores& scores) {
  double log_sum = 0;
  for (const Score& s : scores) log_sum += std::log(s.position_rmse) + std::log(s.velocity_rmse);
  return std::exp(log_sum / double(2 * scores.size()));
}

TrackerConfig kf_with(double spectral_density) {
  TrackerConfig config;
  config.filter.adaptive = false;
  config.filter.spectral_density = spectral_density;
  return config;
}

// Index of the candidate density whose scores MERIT rates lowest.
std::size_t best_density(const std::vector<Scores>& kf,
                         const std::function<double(const Scores&)>& merit) {
  std::size_t best = 0;
  for (std::size_t q = 1; q < kf.size(); ++q) {
    if (merit(kf[q]) < merit(kf[best])) best = q;
  }
  return best;
}

std::string fixed(double v, int digits = 3) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(digits) << v;
  return out.str();
}

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

std::string command_line(int argc, char** argv) {
  std::string text = "build/bin/mpcde-tracker-eval";
  for (int i = 1; i < argc; ++i) text += std::string(" ") + argv[i];
  return text;
}

// How often association goes wrong: crossing pairs through misses, gaps and clutter, and clutter
// alone, for the AKF and the KF.
std::string identity_report(const TrackerConfig& akf, const TrackerConfig& kf) {
  constexpr int kSeeds = 200;
  const std::vector<Crossing> crossings = crossing_scenarios();
  std::ostringstream md;
  md << "\nIdentity through crossings (`track_crossing`: 6 s, closest approach 0.7 m at t = 3 s, "
     << "noise 0.11 m per axis, 20 % misses): runs out of " << kSeeds
     << " in which a track swapped targets, a target was tracked anew or clutter became a "
     << "neighbour. The unit test runs the first 25 seeds without gaps at 0.2 false detections "
     << "per frame and requires none.\n\n| occlusion gaps | false detections / frame | filter |";
  for (const Crossing& c : crossings) md << " " << c.name << " |";
  md << "\n|---|---|---|";
  for (std::size_t i = 0; i < crossings.size(); ++i) md << "---|";
  md << "\n";
  for (double gap_rate_hz : {0.0, 0.2}) {
    DetectorModel detector;
    detector.gap_rate_hz = gap_rate_hz;
    for (double clutter : {0.2, 0.5}) {
      for (const auto& [name, config] : {std::pair{"AKF", akf}, std::pair{"KF", kf}}) {
        const std::string gaps =
            gap_rate_hz > 0 ? number(detector.gap_s) + " s at " + number(gap_rate_hz) + " Hz"
                            : "none";
        md << "| " << gaps << " | " << number(clutter) << " | " << name << " |";
        for (const Crossing& c : crossings) {
          int failed = 0;
          for (int seed = 1; seed <= kSeeds; ++seed) {
            failed += !track_crossing(c, config, detector, clutter, seed).problem.empty();
          }
          md << " " << failed << " |";
        }
        md << "\n";
      }
    }
  }

  md << "\nClutter alone (10 x 10 x 3 m room, AKF): false neighbours confirmed in 10 minutes: ";
  for (double clutter : {0.5, 1.0, 2.0}) {
    NeighbourTracker tracker(akf);
    ClutterSource source(clutter, 7);
    std::set<int> false_neighbours;
    const int64_t frame_us = 40000;
    for (int64_t utime = 0; utime < int64_t(600e6); utime += frame_us) {
      tracker.update(utime, source.frame());
      for (const Track& t : tracker.tracks()) {
        if (t.confirmed()) false_neighbours.insert(t.id);
      }
    }
    md << false_neighbours.size() << " at " << number(clutter) << " per frame"
       << (clutter < 2.0 ? ", " : ".\n");
  }
  return md.str();
}

std::string report(const std::vector<Scenario>& scenarios, const DetectorModel& detector, int runs,
                   const std::string& command) {
  std::vector<Scores> kf;
  for (double q : kSpectralDensities) kf.push_back(score_all(scenarios, kf_with(q)));
  // A KF tuned on slow flight, as a fixed Q usually is; the best single Q over every scenario
  // (tuned on the test data itself: the strongest honest baseline); and an oracle per scenario.
  const std::size_t slow = best_density(kf, [](const Scores& s) { return geometric_mean({s[0]}); });
  const std::size_t single = best_density(kf, geometric_mean);
  const TrackerConfig akf_config;
  const Scores akf = score_all(scenarios, akf_config);

  std::ostringstream md;
  md << "Made by `" << command << "`: " << runs << " seeded runs per scenario, deterministic. "
     << "Detector at " << number(detector.rate_hz) << " Hz, per-axis noise std "
     << number(detector.base_std_m) << " m + " << number(detector.std_per_range)
     << " m per m of range (range sweeping 2-5 m), " << number(detector.miss_probability * 100)
     << " % random misses and " << number(detector.gap_s) << " s occlusion gaps starting at "
     << number(detector.gap_rate_hz) << " Hz. Errors at every detector frame (misses included) "
     << "after the first " << number(kWarmupS) << " s; chi-square gate " << akf_config.gate_chi2
     << ", restart after " << number(akf_config.drop_s) << " s without an accepted detection.\n\n"
     << "- **KF slow**: fixed white-acceleration Q, q = " << number(kSpectralDensities[slow])
     << " m^2/s^3, the best for the low-speed flight.\n"
     << "- **KF**: q = " << number(kSpectralDensities[single])
     << " m^2/s^3, the best single q over all three scenarios (geometric mean of position and "
     << "velocity RMSE).\n"
     << "- **KF\\***: q tuned for each scenario alone by the same merit (an oracle; q in "
        "brackets).\n"
     << "- **AKF**: the tracker's defaults (EMA weight " << number(akf_config.filter.ema_weight_new)
     << ", starting q " << number(akf_config.filter.spectral_density) << ", floor q "
     << number(akf_config.filter.floor_spectral_density) << ", ceiling q "
     << number(akf_config.filter.ceiling_spectral_density) << " m^2/s^3).\n\n"
     << "| scenario | RMSE | KF slow | KF | KF* | AKF | paper KF -> AKF |\n"
     << "|---|---|---|---|---|---|---|\n";
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    const std::size_t oracle =
        best_density(kf, [&](const Scores& all) { return geometric_mean({all[s]}); });
    const std::string oracle_q = " (" + number(kSpectralDensities[oracle]) + ")";
    md << "| " << scenarios[s].name << " | position (m) | " << fixed(kf[slow][s].position_rmse)
       << " | " << fixed(kf[single][s].position_rmse) << " | " << fixed(kf[oracle][s].position_rmse)
       << oracle_q << " | **" << fixed(akf[s].position_rmse) << "** | "
       << scenarios[s].paper_position << " |\n"
       << "| | velocity (m/s) | " << fixed(kf[slow][s].velocity_rmse) << " | "
       << fixed(kf[single][s].velocity_rmse) << " | " << fixed(kf[oracle][s].velocity_rmse)
       << oracle_q << " | **" << fixed(akf[s].velocity_rmse) << "** | "
       << scenarios[s].paper_velocity << " |\n";
  }
  md << "| all three | geometric mean | " << fixed(geometric_mean(kf[slow])) << " | "
     << fixed(geometric_mean(kf[single])) << " | | **" << fixed(geometric_mean(akf)) << "** | |\n\n"
     << "Detections refused by the gate, and restarts (a track lost for t_drop), over all runs:\n\n"
     << "| scenario | KF slow | KF | AKF |\n|---|---|---|---|\n";
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    md << "| " << scenarios[s].name << " | " << kf[slow][s].gated_out << " gated, "
       << kf[slow][s].restarts << " restarts | " << kf[single][s].gated_out << " gated, "
       << kf[single][s].restarts << " restarts | " << akf[s].gated_out << " gated, "
       << akf[s].restarts << " restarts |\n";
  }

  md << "\nAKF sensitivity (position / velocity RMSE). The weight is the paper's; the floor was "
     << "chosen on these same scenarios and on the crossings below:\n\n| EMA weight | floor q |";
  for (const Scenario& s : scenarios) md << " " << s.name << " |";
  md << " geometric mean |\n|---|---|";
  for (std::size_t s = 0; s <= scenarios.size(); ++s) md << "---|";
  md << "\n";
  for (double weight : {0.1, 0.3, 0.5}) {
    for (double floor : {0.2, 0.5, 1.0}) {
      TrackerConfig config;
      config.filter.ema_weight_new = weight;
      config.filter.floor_spectral_density = floor;
      const Scores scores = score_all(scenarios, config);
      md << "| " << number(weight) << " | " << number(floor) << " |";
      for (const Score& s : scores) {
        md << " " << fixed(s.position_rmse) << " / " << fixed(s.velocity_rmse) << " |";
      }
      md << " " << fixed(geometric_mean(scores)) << " |\n";
    }
  }
  md << identity_report(akf_config, kf_with(kSpectralDensities[single]));
  return md.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"AKF-versus-KF comparison of the neighbour tracker's filter", "mpcde-tracker-eval"};
  std::string euroc_path = "/work/shared/data/euroc_V1_02_groundtruth.csv";
  std::string out_path;
  int runs = 5;
  double duration_s = 60;
  app.add_option("--euroc", euroc_path, "EuRoC ground-truth CSV of the real flight");
  app.add_option("--out", out_path, "Markdown file to write (default: standard output)");
  app.add_option("--runs", runs, "seeded runs per scenario")->check(CLI::Range(1, 1000));
  app.add_option("--duration", duration_s, "s, length of each simulated flight")
      ->check(CLI::Range(5.0, 3600.0));
  CLI11_PARSE(app, argc, argv);

  try {
    const DetectorModel detector;
    const ManoeuvreProfile low{0.2, 0.8, 1.5, 0.2};
    const ManoeuvreProfile high{3.0, 5.0, 1.2, 1.0};
    const Trajectory euroc = load_euroc_groundtruth(euroc_path, detector.rate_hz);

    std::vector<Scenario> scenarios = {
        {"simulated, 0.2-0.8 m/s, turns to 1.5 rad/s", "0.14 -> 0.06", "0.29 -> 0.25", {}},
        {"simulated, 3-5 m/s, turns to 1.2 rad/s", "1.40 -> 0.23", "2.87 -> 0.34", {}},
        {"EuRoC V1_02 real flight, 0.9 m/s mean, 2.2 peak", "-", "-", {}}};
    for (int r = 0; r < runs; ++r) {
      const uint64_t seed = 1000 + r;
      scenarios[0].runs.push_back(
          observe(manoeuvring_target(low, duration_s, detector.rate_hz, seed), detector, seed));
      scenarios[1].runs.push_back(
          observe(manoeuvring_target(high, duration_s, detector.rate_hz, seed), detector, seed));
      scenarios[2].runs.push_back(observe(euroc, detector, seed));
    }

    const std::string md = report(scenarios, detector, runs, command_line(argc, argv));
    if (out_path.empty()) {
      std::cout << md;
    } else {
      std::ofstream out(out_path);
      if (!(out << md)) throw std::runtime_error("cannot write " + out_path);
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mpcde-tracker-eval: " << e.what() << "\n";
    return 2;
  }
}
