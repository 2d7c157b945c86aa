// `mpcde`: the command line of the framework.
//   mpcde run SCENARIO.yaml [--seed N] [--out DIR] [--realtime] [--set KEY=VALUE ...]
//   mpcde batch SUITE.yaml [--cores N] [--out DIR] [--variant GLOB] [--seeds FIRST-LAST]
//               [--shard I/N] [--merge DIR] [--tables-only]
//   mpcde generate FAMILY --seed N [--max-vel V] [--out FILE]
//   mpcde channels
// Exit codes: 0 the command completed (whatever the run's outcome), 2 bad input, 1 other failure.
#include "batch.hpp"
#include "live_launcher.hpp"

#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/logs/mcap_export.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/memory.hpp"
#include "mpcde/sim/encounter_generator.hpp"
#include "mpcde/sim/scenario.hpp"
#include "mpcde/sim/simulator.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <tuple>

namespace {

void print_summary(const nlohmann::json& r, const std::string& out_dir) {
  std::printf("\n%s (seed %s, %s, comm %s): %s\n", r["scenario"].get<std::string>().c_str(),
              r["seed"].dump().c_str(), r["pilot"].get<std::string>().c_str(),
              r["comm_model"].get<std::string>().c_str(),
              r["success"].get<bool>() ? "SUCCESS" : "FAILURE");
  std::printf("  simulated %.1f s in %.1f s of wall time (real-time factor %.2f)\n",
              r["sim_time_s"].get<double>(), r["wall_time_s"].get<double>(),
              r["real_time_factor"].get<double>());
  const auto& dmin = r["min_interdrone_distance_m"];
  std::printf("  minimum inter-drone distance %s m, %zu collision(s)\n",
              dmin.is_null() ? "-" : std::to_string(dmin.get<double>()).c_str(),
              r["collisions"].size());
  std::printf("  %-4s %-8s %-9s %-9s %-13s %-9s %-9s\n", "id", "reached", "time [s]", "collided",
              "clearance [m]", "path [m]", "S_obs [m2]");
  for (const auto& d : r["drones"]) {
    std::printf("  %-4d %-8s %-9s %-9s %-13s %-9.1f %-9.1f\n", d["id"].get<int>(),
                d["reached_goal"].get<bool>() ? "yes" : "no",
                d["time_to_goal_s"].is_null() ? "-" : std::to_string(d["time_to_goal_s"].get<double>()).substr(0, 6).c_str(),
                d["collided"].get<bool>() ? "yes" : "no",
                d["min_obstacle_clearance_m"].is_null() ? "-" : std::to_string(d["min_obstacle_clearance_m"].get<double>()).substr(0, 6).c_str(),
                d["path_length_m"].get<double>(), d["observed_area_m2"].get<double>());
  }
  if (r.contains("problems") && !r["problems"].empty()) {
    std::printf("  warnings and rejected messages, counted (their text: %s/run.log):\n", out_dir.c_str());
    for (const auto& p : r["problems"]) {
      std::printf("    %6lld  %-15s %s\n", p["count"].get<long long>(), p["module"].get<std::string>().c_str(),
                  p["kind"].get<std::string>().c_str());
    }
  }
  std::printf("  result: %s/result.json\n  log:    %s/run.lcmlog\n", out_dir.c_str(), out_dir.c_str());
}

// The run's log lines go to OUT_DIR/run.log; the console keeps errors (and, live, the notes on
// where the processes are and how to inspect them) and the progress line.
void quiet_console(const std::string& out_dir, bool live) {
  std::filesystem::create_directories(out_dir);
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(out_dir + "/run.log", true);
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  console->set_level(live ? spdlog::level::info : spdlog::level::err);
  auto logger = std::make_shared<spdlog::logger>("mpcde", spdlog::sinks_init_list{file, console});
  logger->set_level(spdlog::level::info);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
}

}  // namespace

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  mpcde::reuse_freed_memory();
  CLI::App app{"mpcde: communication-denied quadrotor swarm framework"};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "run a scenario in the simulator");
  std::string scenario_path, out_dir;
  uint64_t seed = 0;
  bool realtime = false;
  int base_port = mpcde::BusLayout{}.base_port;
  std::vector<std::string> overrides;
  run->add_option("scenario", scenario_path, "scenario YAML file")->required();
  auto* seed_option = run->add_option("--seed", seed, "override the scenario's seed");
  run->add_option("--out", out_dir, "output folder (default: out/<scenario name>)");
  run->add_flag("--realtime", realtime, "live mode: modules as processes under procman, udpm buses");
  run->add_option("--base-port", base_port, "live mode: world bus port; drone i uses base + i");
  run->add_option("--set", overrides, "KEY=VALUE scenario override, dotted keys (repeatable)");
  std::size_t threads = 0;
  run->add_option("--threads", threads, "threads that render and step the drones (default 0: one per core); "
                                        "the flight does not depend on it")
      ->check(CLI::Range(0, 256));
  bool write_mcap = false;
  run->add_flag("--mcap", write_mcap, "also write the log as run.mcap, for Foxglove (mpcde-log mcap)");

  auto* batch = app.add_subcommand("batch", "run a suite of variants over seeds, in parallel");
  std::string suite_path;
  mpcde::sim::BatchOptions batch_options;
  batch->add_option("suite", suite_path, "suite YAML file")->required();
  batch->add_option("--cores", batch_options.cores, "runs at a time")->check(CLI::Range(1, 256));
  batch->add_option("--out", batch_options.out_dir, "output folder (default: out/<suite name>)");
  batch->add_option("--variant", batch_options.variant_patterns,
                    "run only the variants matching this glob (repeatable); tables cover all");
  std::vector<std::string> seed_ranges;
  batch->add_option("--seeds", seed_ranges,
                    "run only these of the suite's seeds, N or FIRST-LAST (repeatable); tables cover all");
  std::string shard;
  batch->add_option("--shard", shard,
                    "I/N: run every N-th run of the selection from the I-th (shards of one suite)");
  batch->add_option("--merge", batch_options.merge_dirs,
                    "copy the runs of this batch folder that --out lacks first (repeatable)");
  batch->add_flag("--tables-only", batch_options.tables_only, "run nothing, write the tables");

  auto* generate = app.add_subcommand("generate", "write a scenario of an encounter family, drawn from a seed");
  std::string family, generate_out;
  uint64_t generate_seed = 1;
  double generate_speed = 1.0;
  bool list_families = false;
  generate->add_option("family", family, "the encounter family (--list names them)");
  generate->add_option("--seed", generate_seed, "draws the layout (default 1)");
  generate->add_option("--max-vel", generate_speed, "speed limit, m/s (default 1.0)");
  generate->add_option("--out", generate_out, "scenario file to write (default: standard output)");
  generate->add_flag("--list", list_families, "print the families, one a line");

  app.add_subcommand("channels", "print the channel registry (Markdown)");
  CLI11_PARSE(app, argc, argv);

  if (app.got_subcommand("batch")) {
    mpcde::sim::Suite suite;
    try {
      suite = mpcde::sim::load_suite(suite_path);
    } catch (const mpcde::ConfigError& e) {
      std::cerr << "mpcde batch: " << e.what() << "\n";
      return 2;
    }
    try {
      batch_options.seed_ranges = mpcde::sim::parse_seed_ranges(seed_ranges, suite);
    } catch (const std::invalid_argument& e) {
      std::cerr << "mpcde batch: --seeds " << e.what() << "\n";
      return 2;
    }
    if (batch->count("--shard") > 0) {
      try {
        std::tie(batch_options.shard_index, batch_options.shard_count) = mpcde::sim::parse_shard(shard);
      } catch (const std::invalid_argument& e) {
        std::cerr << "mpcde batch: --shard " << e.what() << "\n";
        return 2;
      }
    }
    batch_options.mpcde_bin = std::filesystem::read_symlink("/proc/self/exe").string();
    try {
      return mpcde::sim::run_batch(suite, batch_options) == 0 ? 0 : 1;
    } catch (const std::exception& e) {  // a folder that cannot be read or written
      std::cerr << "\nmpcde batch: " << e.what() << "\n";
      return 1;
    }
  }

  if (app.got_subcommand("generate")) {
    if (list_families) {
      for (const std::string& name : mpcde::sim::encounter_families()) std::cout << name << "\n";
      return 0;
    }
    std::string text;
    try {
      text = mpcde::sim::generate_encounter(family, generate_seed, generate_speed);
    } catch (const std::invalid_argument& e) {
      std::cerr << "mpcde generate: " << e.what() << "\n";
      return 2;
    }
    if (generate_out.empty()) {
      std::cout << text;
      return 0;
    }
    std::ofstream out(generate_out);
    out << text;
    if (!out.flush()) {
      std::cerr << "mpcde generate: cannot write " << generate_out << "\n";
      return 1;
    }
    std::cout << generate_out << "\n";
    return 0;
  }

  if (app.got_subcommand("channels")) {
    std::cout << mpcde::channels::registry_markdown();
    return 0;
  }

  mpcde::sim::Scenario scenario;
  try {
    scenario = mpcde::sim::load_scenario(
        scenario_path, overrides, seed_option->count() ? std::optional<uint64_t>(seed) : std::nullopt);
  } catch (const mpcde::ConfigError& e) {
    std::cerr << "mpcde run: " << e.what() << "\n";
    return 2;
  }
  if (scenario.forest_placed < scenario.forest_requested) {
    spdlog::warn("random_forest: placed {} of {} pillars (region too crowded for min_gap)",
                 scenario.forest_placed, scenario.forest_requested);
  }
  if (out_dir.empty()) out_dir = "out/" + scenario.name;

  try {
    mpcde::sim::RunOptions options;
    options.out_dir = out_dir;
    options.realtime = realtime;
    options.layout.base_port = base_port;
    options.threads = threads;
    const auto started = std::chrono::steady_clock::now();
    const bool terminal = isatty(STDERR_FILENO);
    options.progress = [&, last = -1e9](const mpcde::sim::RunProgress& p) mutable {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      // On a terminal one line, redrawn each second; into a file a line every 5 s.
      if (wall - last < (terminal ? 1.0 : 5.0)) return;
      last = wall;
      std::fprintf(stderr, "%s  t = %5.1f s of %.0f s, real-time factor %.2f, %d of %d drones arrived%s",
                   terminal ? "\r" : "", p.sim_time_s, scenario.duration_s, wall > 0 ? p.sim_time_s / wall : 0.0,
                   p.drones_arrived, p.drones, terminal ? "\033[K" : "\n");
    };
    quiet_console(out_dir, realtime);
    const nlohmann::json result = realtime ? mpcde::sim::run_live(scenario, options)
                                           : mpcde::sim::Simulator(scenario, options).run();
    if (terminal) std::fprintf(stderr, "\n");
    print_summary(result, out_dir);
    if (write_mcap) {
      mpcde::logs::export_mcap(out_dir + "/run.lcmlog", out_dir + "/run.mcap");
      std::printf("  mcap:   %s/run.mcap\n", out_dir.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mpcde run: " << e.what() << "\n";
    return 1;
  }
}
