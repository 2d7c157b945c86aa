// `mpcde-log`: tools for run logs.
//   mpcde-log info LOG                       channels, message counts, rates, time span
//   mpcde-log extract LOG --drone N -o OUT   drone N's channels, unprefixed, for
//                                            `lcm-logplayer -l <drone N's bus URL> OUT`
//   mpcde-log extract LOG --world -o OUT     the world bus's channels
// A damaged or truncated log: every good event before the damage is used, the damage is
// reported with its byte offset, and the exit code is 2.
#include "mpcde/logs/log_reader.hpp"

#include <CLI/CLI.hpp>
#include <lcm/lcm-cpp.hpp>

#include <cstdio>
#include <iostream>
#include <map>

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

}  // namespace

int main(int argc, char** argv) {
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
  CLI11_PARSE(app, argc, argv);
  try {
    if (app.got_subcommand(info_cmd)) return info(path);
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
