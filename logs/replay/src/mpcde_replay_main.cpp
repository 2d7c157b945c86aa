// `mpcde-replay`: process replay of one module, and the comparison of replayed logs.
//   mpcde-replay run --module NAME --log IN --drone N --out OUT [--set KEY=VALUE]... [--pilot P]
//   mpcde-replay diff REF OUT [--ignore CHANNEL[.FIELD]]... [--tolerance FIELD=ABS]...
//                     [--channel CHANNEL]... [--max-report N]
//   mpcde-replay cut LOG --drone N --module NAME... --until SECONDS --out OUT [--pilot P]
// Exit codes: run and cut 0 done, 2 bad input; diff 0 equal, 1 different, 2 bad input.
#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/replay/log_diff.hpp"
#include "mpcde/replay/replay.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <iostream>

namespace {

constexpr int kBadInput = 2;

int run_command(const mpcde::replay::ReplayRequest& request) {
  const auto result = mpcde::replay::replay_module(request);
  std::cout << request.module << " on drone " << request.drone_id << ": " << result.inputs
            << " inputs replayed, " << result.outputs << " outputs written to "
            << request.output_path << "\n";
  for (const auto& [channel, count] : result.inputs_by_channel) {
    // An input the log lacks (not logged, or not published in that run) changes the replay.
    if (count == 0) {
      std::cout << "note: the log has no " << channel << " for drone " << request.drone_id << "\n";
    }
  }
  if (result.damage.empty()) return 0;
  std::cerr << "mpcde-replay: " << result.damage << " (replayed up to there)\n";
  return kBadInput;
}

int cut_command(const mpcde::replay::CutRequest& request) {
  const auto result = mpcde::replay::cut(request);
  std::cout << result.events << " events written to " << request.output_path << "\n";
  if (result.damage.empty()) return 0;
  std::cerr << "mpcde-replay: " << result.damage << " (cut up to there)\n";
  return kBadInput;
}

int diff_command(const std::string& reference, const std::string& replayed,
                 const std::vector<std::string>& ignore, const std::vector<std::string>& tolerances,
                 mpcde::replay::DiffOptions options) {
  for (const auto& i : ignore) options.ignore.push_back(mpcde::replay::parse_ignore(i));
  for (const auto& t : tolerances) options.tolerances.push_back(mpcde::replay::parse_tolerance(t));
  const auto report = mpcde::replay::diff_logs(reference, replayed, options);
  report.print(std::cout);
  return report.equal() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  mpcde::cpu_build::use_baseline_libm(argv);
  CLI::App app{"mpcde-replay: replay one module on a recorded log, compare replayed logs"};
  app.require_subcommand(1);

  mpcde::replay::ReplayRequest replay;
  auto* run = app.add_subcommand("run", "replay one module of the drone stack on a log");
  run->add_option("--module", replay.module, "module of the stack, e.g. tracker")->required();
  run->add_option("--log", replay.input_path,
                  "simulator log (run.lcmlog) or one drone's log (mpcde-log extract)")
      ->required();
  run->add_option("--drone", replay.drone_id, "drone id")->required()->check(CLI::Range(1, 250));
  run->add_option("--out", replay.output_path, "output log of what the module published")
      ->required();
  run->add_option("--set", replay.overrides, "KEY=VALUE module parameter (repeatable)")
      ->allow_extra_args(false);
  run->add_option("--pilot", replay.pilot, "stack the module is taken from")->capture_default_str();

  std::string reference, replayed;
  std::vector<std::string> ignore, tolerances;
  mpcde::replay::DiffOptions diff_options;
  auto* diff = app.add_subcommand("diff", "compare two logs field by field (exit 1 if different)");
  diff->add_option("reference", reference, "reference log")->required();
  diff->add_option("replayed", replayed, "replayed log")->required();
  diff->add_option("--ignore", ignore, "CHANNEL or CHANNEL.FIELD not to compare (repeatable)")
      ->allow_extra_args(false);
  diff->add_option("--tolerance", tolerances, "FIELD=ABS: allowed absolute difference (repeatable)")
      ->allow_extra_args(false);
  diff->add_option("--channel", diff_options.channels, "compare only this channel (repeatable)")
      ->allow_extra_args(false);
  diff->add_option("--max-report", diff_options.max_reported, "differences printed in full")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();

  mpcde::replay::CutRequest cut;
  auto* cut_cmd = app.add_subcommand("cut", "the part of a log that replays of some modules need");
  cut_cmd->add_option("log", cut.input_path, "simulator log or one drone's log")->required();
  cut_cmd->add_option("--drone", cut.drone_id, "drone id")->required()->check(CLI::Range(1, 250));
  cut_cmd->add_option("--module", cut.modules, "keep this module's inputs and outputs (repeatable)")
      ->allow_extra_args(false)
      ->required();
  cut_cmd->add_option("--until", cut.until_s, "seconds after the log's first event")->required();
  cut_cmd->add_option("--out", cut.output_path, "output log")->required();
  cut_cmd->add_option("--pilot", cut.pilot, "stack the modules are taken from")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kBadInput;
  }
  // Module warnings about their input belong in STATUS_<MODULE>, which the replay records.
  spdlog::set_level(spdlog::level::err);
  try {
    if (run->parsed()) return run_command(replay);
    if (cut_cmd->parsed()) return cut_command(cut);
    return diff_command(reference, replayed, ignore, tolerances, diff_options);
  } catch (const std::exception& e) {
    // ReplayError, DiffError and ConfigError name what and where; nothing else is expected.
    std::cerr << "mpcde-replay: " << e.what() << "\n";
    return kBadInput;
  }
}
