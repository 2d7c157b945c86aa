// `mpcde-log`: tools for run logs.
//   mpcde-log info LOG                       channels, message counts, rates, time span
//   mpcde-log extract LOG --drone N -o OUT   drone N's channels, unprefixed, for
//                                            `lcm-logplayer -l <drone N's bus URL> OUT`
//   mpcde-log extract LOG --world -o OUT     the world bus's channels
//   mpcde-log analyze RUN_DIR [--out DIR]    CSV tables and plots of a run folder
//   mpcde-log video RUN_DIR                  RUN_DIR/run.mp4, the animated top view
//   mpcde-log bars TABLE.csv... --out PNG    success rates of `mpcde batch` tables
//   mpcde-log encounters RUN_DIR...          mutual awareness at the drones' close approaches
//   mpcde-log paths REFERENCE_DIR RUN_DIR    how far RUN's paths lie from REFERENCE's, per drone
//   mpcde-log dump LOG [--channel 'D2/*'] [--field tracks.position] [--from S] [--to S]
//                                            the messages, one line each, fields by name
//   mpcde-log mcap LOG -o OUT.mcap [--compression zstd|lz4|none] [--chunk-size BYTES]
//                                            the log as MCAP, for Foxglove
// A damaged or truncated log: every good event before the damage is used, the damage is
// reported with its byte offset, and the exit code is 2.
#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/analysis/plot_scripts.hpp"
#include "mpcde/analysis/path_deviation.hpp"
#include "mpcde/analysis/run_analysis.hpp"
#include "mpcde/logs/log_dump.hpp"
#include "mpcde/logs/log_reader.hpp"
#include "mpcde/logs/mcap_export.hpp"

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace {

int finish(const mpcde::logs::LogReader& reader) {
  if (reader.problem().empty()) return 0;
  std::cerr << "mpcde-log: " << reader.problem() << "\n";
  return 2;
}

int info(const std::string& path) {
  mpcde::logs::LogReader reader(path);
  struct Stats {
    int64_t count = 0, bytes = 0, first = 0, last = 0;
  };
  std::map<std::string, Stats> channels;
  while (auto e = reader.next()) {
    Stats& s = channels[e->channel];
    if (s.count++ == 0) s.first = e->utime;
    s.last = e->utime;
    s.bytes += int64_t(e->data.size());
  }
  std::printf("%-36s %9s %9s %11s %10s\n", "channel", "messages", "rate [Hz]", "bytes", "span [s]");
  for (const auto& [name, s] : channels) {
    const double span = double(s.last - s.first) * 1e-6;
    std::printf("%-36s %9lld %9.1f %11lld %10.2f\n", name.c_str(), (long long)s.count,
                span > 0 ? double(s.count - 1) / span : 0.0, (long long)s.bytes, span);
  }
  std::printf("%lld events\n", (long long)reader.events_read());
  return finish(reader);
}

int extract(const std::string& path, const std::string& prefix, const std::string& out_path) {
  mpcde::logs::LogReader reader(path);
  lcm::LogFile out(out_path, "w");
  if (!out.good()) {
    std::cerr << "mpcde-log: cannot write " << out_path << "\n";
    return 1;
  }
  int64_t written = 0;
  while (auto e = reader.next()) {
    const auto channel = mpcde::logs::strip_prefix(e->channel, prefix);
    if (!channel) continue;
    lcm::LogEvent event;
    event.eventnum = written++;
    event.timestamp = e->utime;
    event.channel = *channel;
    event.datalen = int32_t(e->data.size());
    event.data = e->data.data();
    out.writeEvent(&event);
  }
  std::printf("%lld events of %s written to %s\n", (long long)written, prefix.c_str(), out_path.c_str());
  return finish(reader);
}

// The scripts exit 2 on bad input (named on their stderr), as mpcde-log does; anything else
// that went wrong there is a plain failure.
int script_status(int code) { return code == 0 || code == 2 ? code : 1; }

std::string counts_text(const mpcde::analysis::EncounterCounts& c) {
  auto share = [&](int n) { return c.total() ? 100.0 * n / c.total() : 0.0; };
  char text[160];
  std::snprintf(text, sizeof text, "mutual %d (%.0f %%), one-sided %d (%.0f %%), neither %d (%.0f %%) of %d",
                c.mutual, share(c.mutual), c.one_sided, share(c.one_sided), c.neither, share(c.neither), c.total());
  return text;
}

std::string encounters_text(const mpcde::analysis::EncounterReport& report) {
  if (report.tracks_logged) return counts_text(mpcde::analysis::EncounterCounts::of(report.encounters));
  return std::to_string(report.encounters.size()) + ", no tracks logged";
}

// One line per run folder and the total over those with tracks. A damaged log counts what was
// read before the damage; a folder without a readable log is named and left out. Either makes the
// exit code 2, after the total.
int encounters(const std::vector<std::string>& run_dirs) {
  mpcde::analysis::EncounterCounts total;
  int counted = 0, untracked = 0, bad = 0;
  for (const std::string& dir : run_dirs) {
    std::string damage;
    mpcde::analysis::EncounterReport report;
    try {
      report = mpcde::analysis::encounters_of_run(dir, &damage);
    } catch (const mpcde::analysis::AnalysisError& e) {
      std::fflush(stdout);
      std::cerr << "mpcde-log: " << e.what() << " (left out)\n";
      ++bad;
      continue;
    }
    std::printf("%s: %s\n", dir.c_str(), encounters_text(report).c_str());
    if (!damage.empty()) {
      std::fflush(stdout);
      std::cerr << "mpcde-log: " << damage << " (counted what was read before it)\n";
      ++bad;
    }
    if (report.tracks_logged) {
      total += mpcde::analysis::EncounterCounts::of(report.encounters);
      ++counted;
    } else {
      ++untracked;
    }
  }
  std::string left_out;
  if (untracked) left_out += std::to_string(untracked) + " without tracks";
  if (bad) left_out += (left_out.empty() ? "" : ", ") + std::to_string(bad) + " damaged or unreadable";
  std::printf("total, %d run%s: %s encounters within %.1f m%s\n", counted, counted == 1 ? "" : "s",
              counts_text(total).c_str(), mpcde::analysis::kEncounterDistanceM,
              left_out.empty() ? "" : (" (runs left out or partial: " + left_out + ")").c_str());
  return bad ? 2 : 0;
}

// RUN's paths against REFERENCE's, drone by drone, as a table.
int paths(const std::string& reference_dir, const std::string& run_dir) {
  const auto rows = mpcde::analysis::path_deviation(reference_dir, run_dir);
  std::printf("distance [m] from each point of %s's path to %s's (cruise: from reaching the reference's start height)\n",
              run_dir.c_str(), reference_dir.c_str());
  std::printf("%-4s %8s %8s %8s %8s | %8s %8s %8s %8s\n", "id", "samples", "median", "p95", "max", "cruise", "median",
              "p95", "max");
  for (const auto& r : rows) {
    std::printf("%-4d %8d %8.3f %8.3f %8.3f | %8d %8.3f %8.3f %8.3f\n", r.id, r.samples, r.median_m, r.p95_m, r.max_m,
                r.cruise_samples, r.cruise_median_m, r.cruise_p95_m, r.cruise_max_m);
  }
  return rows.empty() ? 1 : 0;
}

// Writes RUN_DIR's tables (and lists them), then runs plot_run.py with PLOT_ARGS unless there
// are none. A damaged log is analysed as far as it was read, and then exits 2.
int analyze(const std::string& run_dir, const mpcde::analysis::AnalysisOptions& options,
            const std::vector<std::string>& plot_args) {
  const mpcde::analysis::AnalysisReport report = mpcde::analysis::analyze_run(run_dir, options);
  for (const std::string& f : report.files) std::printf("wrote %s\n", f.c_str());
  for (const auto& d : report.observed) {
    std::printf("S_obs of drone %d: %.2f m2 recomputed, %.2f m2 in result.json\n", d.id, d.area_m2,
                d.result_area_m2);
  }
  std::printf("encounters within %.1f m: %s\n", mpcde::analysis::kEncounterDistanceM,
              encounters_text(report.encounters).c_str());
  std::fflush(stdout);  // before the script's own lines
  if (!plot_args.empty()) {
    const int code = script_status(mpcde::analysis::run_plot_script("plot_run.py", plot_args));
    if (code != 0) return code;
  }
  if (report.damage.empty()) return 0;
  std::cerr << "mpcde-log: " << report.damage << " (the tables hold what was read before it)\n";
  return 2;
}

int dump(const std::string& path, const mpcde::logs::DumpOptions& options) {
  const mpcde::logs::DumpSummary summary = mpcde::logs::dump_log(path, options, std::cout);
  std::cout.flush();
  for (const std::string& option : summary.unused) {
    std::cerr << "mpcde-log: note: " << option << " matched nothing in the time span\n";
  }
  if (summary.undecoded) {
    std::cerr << "mpcde-log: " << summary.undecoded << " of " << summary.printed
              << " messages did not decode (printed as their size)\n";
  }
  if (summary.damage.empty()) return 0;
  std::cerr << "mpcde-log: " << summary.damage << "\n";
  return 2;
}

int bars(const std::vector<std::string>& tables, const std::string& png, const std::string& title) {
  std::vector<std::string> args = tables;
  args.insert(args.end(), {"--out", png, "--title", title});
  return script_status(mpcde::analysis::run_plot_script("plot_bars.py", args));
}

int to_mcap(const std::string& path, const std::string& out_path, const std::string& compression,
            std::size_t chunk_size) {
  mpcde::logs::mcap::WriterOptions options;
  options.compression = compression == "zstd"  ? mpcde::logs::mcap::Compression::kZstd
                        : compression == "lz4" ? mpcde::logs::mcap::Compression::kLz4
                                               : mpcde::logs::mcap::Compression::kNone;
  options.chunk_size = chunk_size;
  const auto s = mpcde::logs::export_mcap(path, out_path, options);
  std::cout << out_path << ": " << s.messages << " messages on " << s.topics << " topics\n";
  if (s.undecoded > 0) std::cerr << "mpcde-log mcap: " << s.undecoded << " message(s) of no mpcde type left out\n";
  if (!s.log_problem.empty()) {
    std::cerr << "mpcde-log mcap: " << s.log_problem << "; the messages before it are in " << out_path << "\n";
    return 2;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  CLI::App app{"mpcde-log: tools for mpcde run logs"};
  app.require_subcommand(1);
  std::string path, out_path;
  int drone = 0;
  bool world = false;
  auto* info_cmd = app.add_subcommand("info", "channels, counts, rates and time span of a log");
  info_cmd->add_option("log", path, "log file")->required();
  auto* extract_cmd = app.add_subcommand("extract", "one bus's channels, unprefixed, for lcm-logplayer");
  extract_cmd->add_option("log", path, "simulator log (run.lcmlog)")->required();
  auto* drone_opt = extract_cmd->add_option("--drone", drone, "drone id")->check(CLI::Range(1, 250));
  auto* world_opt = extract_cmd->add_flag("--world", world, "the world bus");
  drone_opt->excludes(world_opt);
  extract_cmd->add_option("-o,--out", out_path, "output log")->required();

  mpcde::analysis::AnalysisOptions analysis;
  bool no_plots = false;
  auto* analyze_cmd = app.add_subcommand("analyze", "CSV tables and plots (top_view.png, distance_yaw.png) of a run folder");
  analyze_cmd->add_option("run_dir", path, "run folder (result.json, run.lcmlog)")->required();
  analyze_cmd->add_option("--out", analysis.out_dir, "output folder (default: the run folder)");
  analyze_cmd->add_flag("--no-plots", no_plots, "tables only");
  auto* video_cmd = app.add_subcommand("video", "RUN_DIR/run.mp4: the animated top view (writes the tables too)");
  video_cmd->add_option("run_dir", path, "run folder (result.json, run.lcmlog)")->required();
  for (auto* cmd : {analyze_cmd, video_cmd}) {
    cmd->add_option("--scenario", analysis.scenario_file, "scenario file, instead of result.json's scenario_file");
  }
  std::vector<std::string> tables;
  std::string title = "Success rate";
  auto* bars_cmd = app.add_subcommand("bars", "success-rate bars of `mpcde batch` tables (METHOD_vSPEED grouped by speed)");
  bars_cmd->add_option("tables", tables, "table.csv files")->required();
  bars_cmd->add_option("--out", out_path, "PNG to write")->required();
  bars_cmd->add_option("--title", title, "title of the figure");
  std::vector<std::string> run_dirs;
  auto* encounters_cmd = app.add_subcommand(
      "encounters", "at each pair of drones' first close approach: did each hold a track of the other");
  encounters_cmd->add_option("run_dirs", run_dirs, "run folders (run.lcmlog)")->required();
  std::string reference_dir, compared_dir;
  auto* paths_cmd = app.add_subcommand("paths", "how far one run's paths lie from another's, per drone");
  paths_cmd->add_option("reference", reference_dir, "the reference run's folder (run.lcmlog)")->required();
  paths_cmd->add_option("run", compared_dir, "the compared run's folder")->required();
  mpcde::logs::DumpOptions dump_options;
  std::vector<std::string> field_patterns;
  double from_s = 0, to_s = 0;
  auto* dump_cmd = app.add_subcommand("dump", "the messages, one line each with their fields by name");
  dump_cmd->add_option("log", path, "log file")->required();
  dump_cmd->add_option("--channel", dump_options.channels, "channel, or shell pattern ('D2/*'); repeatable");
  dump_cmd->add_option("--field", field_patterns, "field path (tracks.position, pieces[0]); repeatable");
  auto* from_opt = dump_cmd->add_option("--from", from_s, "first time [s] of the log's timestamps");
  auto* to_opt = dump_cmd->add_option("--to", to_s, "last time [s]");
  std::string compression = "zstd";
  std::size_t chunk_size = mpcde::logs::mcap::WriterOptions{}.chunk_size;
  auto* mcap_cmd = app.add_subcommand("mcap", "the log as MCAP (every bus's channels as topics, JSON), for Foxglove");
  mcap_cmd->add_option("log", path, "log file (run.lcmlog, or one bus's)")->required();
  mcap_cmd->add_option("-o,--out", out_path, "MCAP file to write")->required();
  mcap_cmd->add_option("--compression", compression, "chunk compression (default zstd)")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}));
  mcap_cmd->add_option("--chunk-size", chunk_size, "uncompressed bytes per chunk (default 1 MiB)")
      ->check(CLI::Range(std::size_t(1024), std::size_t(1) << 30));
  CLI11_PARSE(app, argc, argv);
  try {
    if (app.got_subcommand(mcap_cmd)) {
      return to_mcap(path, out_path, compression, chunk_size);
    }
    if (app.got_subcommand(dump_cmd)) {
      for (const std::string& f : field_patterns) {
        dump_options.fields.push_back(mpcde::logs::FieldPattern::parse(f, "--field '" + f + "'"));
      }
      if (*from_opt) dump_options.from_s = from_s;
      if (*to_opt) dump_options.to_s = to_s;
      return dump(path, dump_options);
    }
    if (app.got_subcommand(info_cmd)) return info(path);
    if (app.got_subcommand(analyze_cmd)) {
      const std::string out = analysis.out_dir.empty() ? path : analysis.out_dir;
      return analyze(path, analysis, no_plots ? std::vector<std::string>{} : std::vector<std::string>{out});
    }
    if (app.got_subcommand(video_cmd)) return analyze(path, analysis, {path, "--video"});
    if (app.got_subcommand(bars_cmd)) return bars(tables, out_path, title);
    if (app.got_subcommand(encounters_cmd)) return encounters(run_dirs);
    if (app.got_subcommand(paths_cmd)) return paths(reference_dir, compared_dir);
    if (drone == 0 && !world) {
      std::cerr << "mpcde-log extract: give --drone N or --world\n";
      return 2;
    }
    return extract(path, world ? "WORLD" : "D" + std::to_string(drone), out_path);
  } catch (const std::exception& e) {
    std::cerr << "mpcde-log: " << e.what() << "\n";
    return 2;
  }
}
