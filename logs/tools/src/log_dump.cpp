#include "mpcde/logs/log_dump.hpp"

#include "mpcde/logs/log_reader.hpp"

#include <fnmatch.h>

#include <cstdio>

namespace mpcde::logs {

namespace {

bool selected(const std::string& channel, const std::vector<std::string>& patterns) {
  if (patterns.empty()) return true;
  for (const std::string& p : patterns) {
    if (fnmatch(p.c_str(), channel.c_str(), 0) == 0) return true;
  }
  return false;
}

bool selected(const std::string& path, const std::vector<FieldPattern>& patterns) {
  if (patterns.empty()) return true;
  for (const FieldPattern& p : patterns) {
    if (p.matches(path)) return true;
  }
  return false;
}

}  // namespace

DumpSummary dump_log(const std::string& path, const DumpOptions& options, std::ostream& out) {
  LogReader reader(path);
  DumpSummary summary;
  while (auto e = reader.next()) {
    const double t = double(e->utime) * 1e-6;
    if ((options.from_s && t < *options.from_s) || (options.to_s && t > *options.to_s)) continue;
    if (!selected(e->channel, options.channels)) continue;
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.3f", t);
    out << stamp << ' ' << e->channel;
    const MessageType* type = find_type(e->data);
    const auto fields = type ? type->flatten(e->data) : std::nullopt;
    if (fields) {
      out << ' ' << type->name;
      for (const Field& f : *fields) {
        if (selected(f.path, options.fields)) out << ' ' << f.path << '=' << to_text(f.value);
      }
    } else {
      ++summary.undecoded;
      out << " (" << e->data.size() << " bytes, "
          << (type ? type->name + " that does not decode" : std::string("of no known type")) << ')';
    }
    out << '\n';
    ++summary.printed;
  }
  summary.damage = reader.problem();
  return summary;
}

}  // namespace mpcde::logs
