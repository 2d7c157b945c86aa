#include "batch.hpp"

#include "children.hpp"

#include "mpcde/analysis/run_analysis.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/sim/encounter_generator.hpp"
#include "mpcde/sim/files.hpp"

#include <nlohmann/json.hpp>

#include <fnmatch.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace mpcde::sim {
namespace {

namespace fs = std::filesystem;

struct Job {
  const SuiteVariant* variant;
  int seed;
  fs::path dir;
};

std::optional<nlohmann::json> read_result(const fs::path& dir) {
  std::ifstream in(dir / "result.json");
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;  // not a result (written before results were atomic): run it again
  }
}

// The generated scenario of JOB's family variant ("" for the suite's own scenario).
std::string generated_scenario(const Job& job) {
  return job.variant->family.empty()
             ? ""
             : generate_encounter(job.variant->family, uint64_t(job.seed), job.variant->max_vel_mps);
}

// JOB's result if its folder holds one of this very run: the seed, the overrides and (for a
// generated family) the scenario the suite gives it now. One from other inputs (the suite's
// variant edited, the generator changed) is not reused, nor counted in the tables: with a note.
std::optional<nlohmann::json> result_of(const Job& job) {
  auto r = read_result(job.dir);
  if (!r) return std::nullopt;
  std::string differs;
  if (!r->contains("seed") || (*r)["seed"] != job.seed) differs = "seed";
  if (!r->contains("overrides") || (*r)["overrides"] != nlohmann::json(job.variant->overrides)) {
    differs = "overrides";
  }
  if (!job.variant->family.empty()) {
    std::ifstream in(job.dir / "scenario.yaml");
    std::stringstream stored;
    stored << in.rdbuf();
    if (stored.str() != generated_scenario(job)) differs = "generated scenario";
  }
  if (differs.empty()) return r;
  std::fprintf(stderr, "batch: %s holds a run of other inputs (its %s differs): not reused\n",
               job.dir.c_str(), differs.c_str());
  return std::nullopt;
}

// Per-variant aggregate over its runs.
struct Summary {
  int runs = 0, successes = 0, runs_with_collision = 0, drone_collisions = 0;
  int drones = 0, drones_arrived = 0;
  std::vector<double> min_distances, times_to_goal, observed_areas;
  int encounters = 0;                  // in every run with a readable log
  analysis::EncounterCounts awareness;  // in the runs that logged tracks
  bool tracks_logged = false;           // by any of its runs
};

// A run's encounters as the tables count them: how many, and how aware the drones were when
// they logged tracks.
struct RunEncounters {
  int count = 0;
  std::optional<analysis::EncounterCounts> awareness;
};

// A run's encounters (mpcde-log encounters), from its run.lcmlog: those read before the damage
// of a damaged log, and none when the log cannot be read; either with a warning.
std::optional<RunEncounters> encounters_of(const fs::path& dir) {
  try {
    std::string damage;
    const analysis::EncounterReport report = analysis::encounters_of_run(dir.string(), &damage);
    if (!damage.empty()) std::fprintf(stderr, "batch: %s (encounters counted up to it)\n", damage.c_str());
    RunEncounters run{int(report.encounters.size()), std::nullopt};
    if (report.tracks_logged) run.awareness = analysis::EncounterCounts::of(report.encounters);
    return run;
  } catch (const analysis::AnalysisError& e) {
    std::fprintf(stderr, "batch: %s (no encounters counted)\n", e.what());
    return std::nullopt;
  }
}

// The shares of S's encounters that were mutual and that neither drone saw; NaN (printed "-")
// when none of its runs logged a track (the sharing baselines have no tracker) or it had none.
std::pair<double, double> encounter_rates(const Summary& s) {
  const int n = s.awareness.total();
  if (!s.tracks_logged || n == 0) return {std::nan(""), std::nan("")};
  return {double(s.awareness.mutual) / n, double(s.awareness.neither) / n};
}

double mean(const std::vector<double>& v) {
  if (v.empty()) return std::nan("");
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string number(double v, int digits = 2) {
  if (!std::isfinite(v)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

// "53 %", or "-" for NaN.
std::string percent(double share) { return std::isfinite(share) ? number(100 * share, 0) + " %" : "-"; }

void add_run(Summary& s, const nlohmann::json& r, const std::optional<RunEncounters>& encounters) {
  ++s.runs;
  if (encounters) s.encounters += encounters->count;
  if (encounters && encounters->awareness) {
    s.awareness += *encounters->awareness;
    s.tracks_logged = true;
  }
  s.successes += r["success"].get<bool>();
  s.runs_with_collision += !r["collisions"].empty();
  for (const auto& c : r["collisions"]) s.drone_collisions += c["kind"] == "drone";
  if (!r["min_interdrone_distance_m"].is_null()) {
    s.min_distances.push_back(r["min_interdrone_distance_m"].get<double>());
  }
  for (const auto& d : r["drones"]) {
    ++s.drones;
    s.drones_arrived += d["reached_goal"].get<bool>();
    if (!d["time_to_goal_s"].is_null()) s.times_to_goal.push_back(d["time_to_goal_s"].get<double>());
    s.observed_areas.push_back(d["observed_area_m2"].get<double>());
  }
}

// A suite of families' row over all of VARIANT's families: "mpcde_v1.0/all".
std::string all_families(const SuiteVariant& variant) {
  return variant.name.substr(0, variant.name.find('/')) + "/all";
}

void write_tables(const Suite& suite, const std::vector<Job>& jobs, const fs::path& out) {
  std::map<std::string, Summary> summaries;
  std::ostringstream runs, csv, md;
  runs << "variant,seed,success,collisions,min_interdrone_distance_m,sim_time_s,"
          "encounters,mutual_encounters,neither_encounters\n";
  for (const Job& job : jobs) {
    const auto r = result_of(job);
    if (!r) continue;
    const auto encounters = encounters_of(job.dir);
    add_run(summaries[job.variant->name], *r, encounters);
    if (!job.variant->family.empty()) add_run(summaries[all_families(*job.variant)], *r, encounters);
    // Empty: no readable log; the shares also without a tracker.
    std::string encounter_columns = ",,";
    if (encounters) {
      const auto& aware = encounters->awareness;
      encounter_columns = std::to_string(encounters->count) + "," +
                          (aware ? std::to_string(aware->mutual) + "," + std::to_string(aware->neither) : ",");
    }
    runs << job.variant->name << "," << job.seed << "," << (*r)["success"].get<bool>() << ","
         << (*r)["collisions"].size() << ","
         << ((*r)["min_interdrone_distance_m"].is_null() ? "" : (*r)["min_interdrone_distance_m"].dump())
         << "," << (*r)["sim_time_s"].dump() << "," << encounter_columns << "\n";
  }
  csv << "variant,runs,success_rate,drones_arrived_rate,runs_with_collision,drone_collisions,"
         "min_interdrone_distance_m_min,min_interdrone_distance_m_median,"
         "time_to_goal_s_mean,observed_area_m2_mean,encounters,mutual_encounter_rate,neither_encounter_rate\n";
  std::string source = "`" + suite.scenario_path + "`";
  if (!suite.families.empty()) {
    source = "the generated families";
    for (const std::string& f : suite.families) source += (f == suite.families[0] ? " " : ", ") + f;
  }
  md << "# " << suite.name << "\n\n"
     << "`mpcde batch` on " << source << ", seeds " << suite.first_seed << " to "
     << suite.first_seed + suite.seed_count - 1 << ".\n\n"
     << "| variant | runs | success | drones arrived | runs with collision | drone collisions | min distance (min / median) [m] | time to goal [s] | S_obs per drone [m2] | encounters: mutual / neither |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  // Rows in the suite's order; in a suite of families each variant's last family is followed by
  // its row over all families.
  std::vector<std::string> rows;
  for (const SuiteVariant& v : suite.variants) {
    rows.push_back(v.name);
    if (!v.family.empty() && v.family == suite.families.back()) rows.push_back(all_families(v));
  }
  for (const std::string& row : rows) {
    const Summary& s = summaries[row];
    const double rate = s.runs ? double(s.successes) / s.runs : std::nan("");
    const double arrived = s.drones ? double(s.drones_arrived) / s.drones : std::nan("");
    const auto [mutual, neither] = encounter_rates(s);
    const double dmin = s.min_distances.empty() ? std::nan("")
                                                : *std::min_element(s.min_distances.begin(), s.min_distances.end());
    csv << row << "," << s.runs << "," << number(rate, 3) << "," << number(arrived, 3) << "," << s.runs_with_collision << ","
        << s.drone_collisions << "," << number(dmin, 3) << "," << number(median(s.min_distances), 3)
        << "," << number(mean(s.times_to_goal), 2) << "," << number(mean(s.observed_areas), 1) << ","
        << s.encounters << "," << number(mutual, 3) << "," << number(neither, 3) << "\n";
    md << "| " << row << " | " << s.runs << " | " << number(100 * rate, 0) << " % | "
       << number(100 * arrived, 0) << " % | "
       << s.runs_with_collision << " | " << s.drone_collisions << " | " << number(dmin) << " / "
       << number(median(s.min_distances)) << " | " << number(mean(s.times_to_goal), 1) << " | "
       << number(mean(s.observed_areas), 1) << " | " << s.encounters << ": " << percent(mutual) << " / "
       << percent(neither) << " |\n";
  }
  write_file_atomically((out / "runs.csv").string(), runs.str());
  write_file_atomically((out / "table.csv").string(), csv.str());
  write_file_atomically((out / "table.md").string(), md.str());
}

// Copies JOB's run from the batch folder FROM into JOB's folder if FROM holds a result of it
// and JOB's folder does not; returns whether it did.
bool merge_run(const Job& job, const fs::path& out, const fs::path& from) {
  const Job there{job.variant, job.seed, from / fs::relative(job.dir, out)};
  if (!fs::exists(there.dir / "result.json") || result_of(job) || !result_of(there)) return false;
  fs::remove_all(job.dir);
  fs::create_directories(job.dir.parent_path());
  fs::copy(there.dir, job.dir, fs::copy_options::recursive);
  return true;
}

}  // namespace

Suite load_suite(const std::string& path) {
  const ConfigNode root = ConfigNode::load_file(path);
  Suite suite;
  suite.name = root.get<std::string>("name");
  if (root.has("families") == root.has("scenario")) {
    root.fail("give either a scenario or the families of generated encounters");
  }
  if (root.has("scenario")) {
    const fs::path scenario = root.get<std::string>("scenario");
    suite.scenario_path = (scenario.is_absolute() ? scenario : fs::path(path).parent_path() / scenario)
                              .lexically_normal()
                              .string();
    if (!fs::exists(suite.scenario_path)) {
      root.fail_key("scenario", "no such file: " + suite.scenario_path);
    }
  } else {
    suite.families = root.get<std::vector<std::string>>("families");
    if (suite.families.empty()) root.fail_key("families", "name at least one family");
    const auto& known = encounter_families();
    for (const std::string& f : suite.families) {
      if (std::find(known.begin(), known.end(), f) == known.end()) {
        root.fail_key("families", "'" + f + "' is not one of: " + encounter_family_list());
      }
      if (std::count(suite.families.begin(), suite.families.end(), f) > 1) {
        root.fail_key("families", "'" + f + "' is named twice");
      }
    }
  }
  const ConfigNode seeds = root.child("seeds");
  suite.first_seed = seeds.get<int>("first");
  suite.seed_count = seeds.get<int>("count");
  if (suite.first_seed < 0) seeds.fail_key("first", "must be zero or positive");
  if (suite.seed_count < 1) seeds.fail_key("count", "must be at least 1");
  seeds.finish();
  std::vector<std::string> names;
  for (const ConfigNode& v : root.list("variants")) {
    SuiteVariant variant;
    variant.name = v.get<std::string>("name");
    if (variant.name.empty() || variant.name.find_first_of("/ ") != std::string::npos) {
      v.fail_key("name", "must be non-empty, without '/' or spaces");
    }
    if (std::count(names.begin(), names.end(), variant.name)) {
      v.fail_key("name", "duplicate variant '" + variant.name + "'");
    }
    names.push_back(variant.name);
    variant.overrides = v.get_or<std::vector<std::string>>("set", {});
    if (suite.families.empty()) {
      suite.variants.push_back(variant);
    } else {
      variant.max_vel_mps = v.get<double>("max_vel");
      if (!(variant.max_vel_mps > 0) || !std::isfinite(variant.max_vel_mps)) {
        v.fail_key("max_vel", "must be a positive number");
      }
      for (const std::string& family : suite.families) {
        SuiteVariant expanded = variant;
        expanded.name = variant.name + "/" + family;
        expanded.family = family;
        suite.variants.push_back(expanded);
      }
    }
    v.finish();
  }
  if (suite.variants.empty()) root.fail_key("variants", "at least one variant is needed");
  root.finish();
  return suite;
}

std::vector<std::pair<int, int>> parse_seed_ranges(const std::vector<std::string>& texts, const Suite& suite) {
  static const std::regex kRange(R"(([0-9]{1,9})(?:-([0-9]{1,9}))?)");
  const auto range_text = [](int first, int last) {
    return first == last ? std::to_string(first) : std::to_string(first) + "-" + std::to_string(last);
  };
  const int last_seed = suite.first_seed + suite.seed_count - 1;
  std::vector<std::pair<int, int>> ranges;
  for (const std::string& text : texts) {
    std::smatch m;
    if (!std::regex_match(text, m, kRange)) {
      throw std::invalid_argument("'" + text + "': expected a seed N or a range FIRST-LAST");
    }
    const int first = std::stoi(m[1]);
    const int last = m[2].matched ? std::stoi(m[2]) : first;
    if (last < first) throw std::invalid_argument("'" + text + "': FIRST is after LAST");
    if (first < suite.first_seed || last > last_seed) {
      throw std::invalid_argument("'" + range_text(first, last) + "' is not within the suite's seeds " +
                                  range_text(suite.first_seed, last_seed));
    }
    ranges.emplace_back(first, last);
  }
  return ranges;
}

std::pair<int, int> parse_shard(const std::string& text) {
  static const std::regex form(R"(([0-9]{1,4})/([0-9]{1,4}))");
  std::smatch m;
  if (!std::regex_match(text, m, form)) {
    throw std::invalid_argument("'" + text + "': expected I/N, e.g. 2/8");
  }
  const int index = std::stoi(m[1]), count = std::stoi(m[2]);
  if (count < 1 || index < 1 || index > count) {
    throw std::invalid_argument("'" + text + "': I must be 1 to N");
  }
  return {index, count};
}

int run_batch(const Suite& suite, const BatchOptions& options) {
  const fs::path out = options.out_dir.empty() ? fs::path("out") / suite.name : fs::path(options.out_dir);
  fs::create_directories(out);
  std::vector<std::string> merge_dirs;
  for (const std::string& dir : options.merge_dirs) {
    // A shard that never started has no folder: the tables then count the runs that are there.
    if (fs::is_directory(dir)) {
      merge_dirs.push_back(dir);
    } else {
      std::fprintf(stderr, "batch %s: --merge %s is not a folder: skipped\n", suite.name.c_str(), dir.c_str());
    }
  }
  std::vector<Job> jobs, pending;
  std::size_t done_before = 0, merged = 0, selection = 0, selected_missing = 0;
  // Seed by seed, every variant in turn: a suite stopped early has compared its variants on the
  // same seeds.
  for (int seed = suite.first_seed; seed < suite.first_seed + suite.seed_count; ++seed) {
    for (const SuiteVariant& v : suite.variants) {
      jobs.push_back({&v, seed, out / "runs" / v.name / ("seed" + std::to_string(seed))});
      for (const std::string& from : merge_dirs) {
        if (merge_run(jobs.back(), out, from)) ++merged;
      }
      const bool in_selection =
          (options.variant_patterns.empty() ||
           std::any_of(options.variant_patterns.begin(), options.variant_patterns.end(),
                       [&](const std::string& p) { return fnmatch(p.c_str(), v.name.c_str(), 0) == 0; })) &&
          (options.seed_ranges.empty() ||
           std::any_of(options.seed_ranges.begin(), options.seed_ranges.end(),
                       [&](const auto& r) { return r.first <= seed && seed <= r.second; }));
      // The shard is taken of the selection, done runs included, so a resumed shard keeps its runs.
      const bool selected = in_selection && !options.tables_only &&
                            int(selection % std::size_t(options.shard_count)) == options.shard_index - 1;
      if (in_selection) ++selection;
      if (result_of(jobs.back())) {
        ++done_before;
      } else if (selected) {
        pending.push_back(jobs.back());
      } else if (in_selection && options.tables_only) {
        ++selected_missing;
      }
    }
  }
  if (!options.merge_dirs.empty()) std::fprintf(stderr, "batch %s: %zu runs merged\n", suite.name.c_str(), merged);
  const std::string shard = options.shard_count > 1 ? " (shard " + std::to_string(options.shard_index) + "/" +
                                                          std::to_string(options.shard_count) + ")"
                                                    : "";
  std::fprintf(stderr, "batch %s: %zu runs, %zu done before, %zu to run%s on %d cores\n",
               suite.name.c_str(), jobs.size(), done_before, pending.size(), shard.c_str(),
               options.cores);
  // A run takes one thread while other runs wait for a slot: threads of runs that take turns on
  // the cores cost CPU time (two six-drone runs side by side on 2 cores: 2.3 % more each on 2
  // threads than on 1). The last runs may use twice their share of the cores, so that at a
  // suite's end they spread over the cores the finished ones leave idle (swarm_speed's six runs
  // on 2 cores: 108 -> 105 s).
  const int cores = std::max(1, int(std::thread::hardware_concurrency()));
  const int tail_threads = std::clamp(2 * cores / options.cores, 1, cores);
  const auto started = std::chrono::steady_clock::now();
  std::map<pid_t, const Job*> running;
  std::size_t next = 0, finished = 0;
  int failures = 0;
  while (next < pending.size() || !running.empty()) {
    while (next < pending.size() && int(running.size()) < options.cores) {
      const Job& job = pending[next++];
      const int threads = pending.size() - next >= std::size_t(options.cores) ? 1 : tail_threads;
      fs::create_directories(job.dir);
      fs::remove(job.dir / "result.json");  // of other inputs, or none: the folder is this run's now
      std::string scenario = suite.scenario_path;
      if (!job.variant->family.empty()) {
        scenario = (job.dir / "scenario.yaml").string();
        write_file_atomically(scenario, generated_scenario(job));
      }
      std::vector<std::string> argv = {options.mpcde_bin, "run", scenario, "--seed",
                                       std::to_string(job.seed), "--out", job.dir.string(), "--threads",
                                       std::to_string(threads)};
      for (const auto& o : job.variant->overrides) {
        argv.push_back("--set");
        argv.push_back(o);
      }
      running[spawn(argv, (job.dir / "run.log").string())] = &job;
    }
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    ++finished;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || !result_of(*it->second)) {
      ++failures;
      std::fprintf(stderr, "\n  %s seed %d failed: see %s\n", it->second->variant->name.c_str(),
                   it->second->seed, (it->second->dir / "run.log").c_str());
    }
    running.erase(it);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    const double eta = wall / double(finished) * double(pending.size() - finished);
    std::fprintf(stderr, "\r  [%zu/%zu] %.0f s elapsed, about %.0f s left   ", finished,
                 pending.size(), wall, eta);
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::fprintf(stderr, "\n  %zu runs in %.0f s (%.0f runs per hour)\n", pending.size(), wall,
               wall > 0 ? double(pending.size()) * 3600.0 / wall : 0.0);
  write_tables(suite, jobs, out);
  std::printf("tables: %s/table.md, %s/table.csv, %s/runs.csv\n", out.c_str(), out.c_str(), out.c_str());
  if (selected_missing > 0) {
    std::fprintf(stderr, "batch %s: %zu runs of the selection have no result\n", suite.name.c_str(),
                 selected_missing);
  }
  return failures + int(selected_missing);
}

}  // namespace mpcde::sim
