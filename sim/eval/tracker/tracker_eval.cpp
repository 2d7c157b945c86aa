// mpcde-tracker-eval: the AKF-versus-KF comparison (paper Sec. V) as one deterministic command.
// Every filter sees the same detections of each scenario, one target at a time: only detections
// inside the chi-square gate update it, and it restarts after t_drop without one (the tracker's
// reach gate and speed limit are not applied: the high-speed targets fly 3-5 m/s).
// --from-logs adds the same filters on the real detector's output in simulator logs.
#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/eval/log_replay.hpp"
#include "mpcde/eval/rmse.hpp"
#include "mpcde/eval/target_simulation.hpp"

#include <CLI/CLI.hpp>

#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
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

// The paper's KF -> AKF RMSE (its Table "AKF vs KF", Sec. V-B-2), "-" where it reports none.
struct PaperFigures {
  std::string position, velocity;
};
const PaperFigures kPaperLowSpeed{"0.14 -> 0.06", "0.29 -> 0.25"};
const PaperFigures kPaperHighSpeed{"1.40 -> 0.23", "2.87 -> 0.34"};
const PaperFigures kPaperNone{"-", "-"};

struct Scenario {
  std::string name;
  PaperFigures paper;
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
  ErrorAccumulator errors;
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
      errors.add(filter->position() - f.truth.position, filter->velocity() - f.truth.velocity);
    }
  }
  result.position_rmse = errors.position_rmse();
  result.velocity_rmse = errors.velocity_rmse();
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

// The position error's median and 95th percentile, or "-" without samples.
std::string quantiles_cell(const ErrorAccumulator& e) {
  if (e.samples() == 0) return "-";
  return fixed(e.position_quantile(0.5)) + " / " + fixed(e.position_quantile(0.95));
}

// Position and velocity RMSE, each "-" without samples.
std::string rmse_cells(const ErrorAccumulator& e, const std::string& between) {
  if (e.samples() == 0) return "-" + between + "-";
  return fixed(e.position_rmse()) + between + fixed(e.velocity_rmse());
}

// The filters on what the real detector saw in the simulator (paper Sec. V-B-2): every drone's
// DETECTIONS in LOGS replayed through the tracker module with each configuration.
std::string logs_report(const std::vector<std::string>& logs,
                        const std::vector<std::pair<std::string, TrackerConfig>>& filters) {
  constexpr double kLowMps = 0.8, kHighMps = 1.5;
  constexpr double kAny = std::numeric_limits<double>::infinity();
  const std::vector<SpeedBin> bins = {
      {"low, below " + number(kLowMps) + " m/s", 0, kLowMps},
      {number(kLowMps) + "-" + number(kHighMps) + " m/s", kLowMps, kHighMps},
      {"high, " + number(kHighMps) + " m/s and above", kHighMps, kAny},
      {"all", 0, kAny}};
  const std::vector<PaperFigures> paper = {kPaperLowSpeed, kPaperNone, kPaperHighSpeed, kPaperNone};
  std::vector<TrackerConfig> configs;
  for (const auto& f : filters) configs.push_back(f.second);
  const LogReplay replay = replay_logs(logs, configs, bins);
  if (replay.detection_lists == replay.lists_without_truth) {
    std::string why;
    for (const std::string& s : replay.damaged) why += "; " + s;
    for (const std::string& s : replay.unscored) why += "; " + s;
    throw std::runtime_error("--from-logs: no log with both detections and truth (" +
                             std::to_string(logs.size()) + " read)" + why);
  }

  std::ostringstream md;
  md << "\nOn the real detector's output in the simulator (paper Sec. V-B-2): " << logs.size()
     << " logs, " << replay.logs_scored << " with detections and truth; " << replay.streams
     << " drones' `D<id>/DETECTIONS`, " << replay.detection_lists << " detection lists, "
     << fixed(replay.flight_s, 1) << " s of flight. Each drone's detections are replayed through "
     << "the tracker module (its input checks, association, confirmation, hold and drop) once "
     << "per filter, and every confirmed track (active or unseen) is scored at every detection "
     << "list against the truth (`WORLD/WORLD_TRUTH`, interpolated to the image's capture time) "
     << "of the drone it follows. A track follows a drone when it is within " << number(kOnTargetM)
     << " m of it and no other drone is within " << number(kDronesApartM)
     << " m of that drone (the observer is never a candidate); it is scored against the drone "
     << "it followed last, while that drone is the nearest to it. **off**: frames at which "
     << "another drone was nearer (the track had lost its drone or was being taken over), not "
     << "scored. **identity switches**: a track following one drone, then another. Bins by the "
     << "true speed of the drone at that instant. **median / 95 %**: of the position error's norm, "
     << "which a few large errors, deciding an RMSE, cannot move. **at updates**: RMSE at the "
     << "frames at which the track took a detection (no coasting). **detections**: each "
     << "detection against the nearest drone but the observer (" << replay.false_detections
     << " farther than " << number(kDetectionMatchM) << " m from every drone left out).\n\n"
     << "| target speed | filter | position RMSE (m) | velocity RMSE (m/s) | position error median "
     << "/ 95 % (m) | at updates (m / m/s) | samples | off | tracks | identity switches |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (std::size_t b = 0; b < bins.size(); ++b) {
    const ErrorAccumulator& d = replay.detections[b];
    md << "| " << bins[b].name << " | detections | "
       << (d.samples() > 0 ? fixed(d.position_rmse()) : "-") << " | - | " << quantiles_cell(d)
       << " | - | " << d.samples() << " | | | |\n";
    for (std::size_t f = 0; f < filters.size(); ++f) {
      const BinScore& s = replay.filters[f].bins[b];
      md << "| | " << filters[f].first << " | " << rmse_cells(s.errors, " | ") << " | "
         << quantiles_cell(s.errors) << " | " << rmse_cells(s.updated_errors, " / ") << " | "
         << s.errors.samples() << " | " << s.off_samples << " | " << s.tracks << " | "
         << s.identity_switches << " |\n";
    }
    if (paper[b].position != kPaperNone.position) {
      md << "| | paper KF -> AKF | " << paper[b].position << " | " << paper[b].velocity
         << " | | | | | | |\n";
    }
  }
  md << "\nConfirmed tracks that never followed a drone (not scored):";
  for (std::size_t f = 0; f < filters.size(); ++f) {
    md << (f ? ", " : " ") << filters[f].first << " " << replay.filters[f].false_tracks() << " of "
       << replay.filters[f].tracks.size();
  }
  md << ". Detection lists outside the truth's span (replayed, not scored): "
     << replay.lists_without_truth << "; rejected by the tracker: " << replay.lists_rejected
     << "; detections it dropped: " << replay.detections_dropped << ".\n";
  for (const std::string& s : replay.damaged) {
    md << "- Damaged log, read up to the damage: " << s << "\n";
  }
  for (const std::string& s : replay.unscored) md << "- Not scored: " << s << "\n";
  return md.str();
}

std::string report(const std::vector<Scenario>& scenarios, const DetectorModel& detector, int runs,
                   const std::string& command, const std::vector<std::string>& logs) {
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
       << scenarios[s].paper.position << " |\n"
       << "| | velocity (m/s) | " << fixed(kf[slow][s].velocity_rmse) << " | "
       << fixed(kf[single][s].velocity_rmse) << " | " << fixed(kf[oracle][s].velocity_rmse)
       << oracle_q << " | **" << fixed(akf[s].velocity_rmse) << "** | "
       << scenarios[s].paper.velocity << " |\n";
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
  if (!logs.empty()) {
    md << logs_report(logs, {{"KF slow", kf_with(kSpectralDensities[slow])},
                             {"KF", kf_with(kSpectralDensities[single])},
                             {"**AKF**", akf_config}});
  }
  return md.str();
}

}  // namespace

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  CLI::App app{"AKF-versus-KF comparison of the neighbour tracker's filter", "mpcde-tracker-eval"};
  std::string euroc_path = "/work/shared/data/euroc_V1_02_groundtruth.csv";
  std::string out_path;
  int runs = 5;
  double duration_s = 60;
  std::vector<std::string> log_paths;
  app.add_option("--euroc", euroc_path, "EuRoC ground-truth CSV of the real flight");
  app.add_option("--out", out_path, "Markdown file to write (default: standard output)");
  app.add_option("--runs", runs, "seeded runs per scenario")->check(CLI::Range(1, 1000));
  app.add_option("--duration", duration_s, "s, length of each simulated flight")
      ->check(CLI::Range(5.0, 3600.0));
  app.add_option("--from-logs", log_paths,
                 "simulator logs (run.lcmlog), run folders, or directories searched recursively "
                 "for run.lcmlog: the filters also on their DETECTIONS, scored against "
                 "WORLD/WORLD_TRUTH");
  CLI11_PARSE(app, argc, argv);

  try {
    // Before minutes of simulation: a mistyped log path fails at once.
    const std::vector<std::string> logs = find_run_logs(log_paths);
    const DetectorModel detector;
    const ManoeuvreProfile low{0.2, 0.8, 1.5, 0.2};
    const ManoeuvreProfile high{3.0, 5.0, 1.2, 1.0};
    const Trajectory euroc = load_euroc_groundtruth(euroc_path, detector.rate_hz);

    std::vector<Scenario> scenarios = {
        {"simulated, 0.2-0.8 m/s, turns to 1.5 rad/s", kPaperLowSpeed, {}},
        {"simulated, 3-5 m/s, turns to 1.2 rad/s", kPaperHighSpeed, {}},
        {"EuRoC V1_02 real flight, 0.9 m/s mean, 2.2 peak", kPaperNone, {}}};
    for (int r = 0; r < runs; ++r) {
      const uint64_t seed = 1000 + r;
      scenarios[0].runs.push_back(
          observe(manoeuvring_target(low, duration_s, detector.rate_hz, seed), detector, seed));
      scenarios[1].runs.push_back(
          observe(manoeuvring_target(high, duration_s, detector.rate_hz, seed), detector, seed));
      scenarios[2].runs.push_back(observe(euroc, detector, seed));
    }

    const std::string md = report(scenarios, detector, runs, command_line(argc, argv), logs);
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
