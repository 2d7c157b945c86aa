#include "mpcde/logs/log_dump.hpp"

#include "mpcde/logs/log_reader.hpp"

#include <fnmatch.h>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace mpcde::logs {

namespace {

std::string without_bus(const std::string& channel) {
  const auto slash = channel.find('/');
  return slash == std::string::npos ? channel : channel.substr(slash + 1);
}

// Whether CHANNEL, or CHANNEL without its bus prefix, matches a pattern (USED marks each that does).
bool channel_selected(const std::string& channel, const std::vector<std::string>& patterns,
                      std::vector<bool>& used) {
  if (patterns.empty()) return true;
  bool any = false;
  for (std::size_t i = 0; i < patterns.size(); ++i) {
    const char* p = patterns[i].c_str();
    if (fnmatch(p, channel.c_str(), 0) == 0 || fnmatch(p, without_bus(channel).c_str(), 0) == 0) {
      used[i] = any = true;
    }
  }
  return any;
}

bool field_selected(const std::string& path, const std::vector<FieldPattern>& patterns,
                    std::vector<bool>& used) {
  bool any = false;
  for (std::size_t i = 0; i < patterns.size(); ++i) {
    if (patterns[i].matches(path)) used[i] = any = true;
  }
  return any;
}

int64_t to_utime(double s) { return std::llround(s * 1e6); }

}  // namespace

DumpSummary dump_log(const std::string& path, const DumpOptions& options, std::ostream& out) {
  LogReader reader(path);
  DumpSummary summary;
  std::vector<bool> channel_used(options.channels.size()), field_used(options.fields.size());
  // Whole microseconds: a bound typed as 0.1 s takes the message stamped 100000 us.
  const std::optional<int64_t> from = options.from_s ? std::optional(to_utime(*options.from_s)) : std::nullopt;
  const std::optional<int64_t> to = options.to_s ? std::optional(to_utime(*options.to_s)) : std::nullopt;
  while (auto e = reader.next()) {
    if ((from && e->utime < *from) || (to && e->utime > *to)) continue;
    if (!channel_selected(e->channel, options.channels, channel_used)) continue;
    std::ostringstream line;
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.3f", double(e->utime) / 1e6);
    line << stamp << ' ' << e->channel;
    const MessageType* type = find_type(e->data);
    const auto fields = type ? type->flatten(e->data) : std::nullopt;
    if (fields) {
      line << ' ' << type->name;
      int shown = 0;
      for (const Field& f : *fields) {
        if (options.fields.empty()) {
          if (shown == options.max_fields) {
            line << " ... (" << fields->size() - std::size_t(shown) << " more: choose with --field)";
            break;
          }
        } else if (!field_selected(f.path, options.fields, field_used)) {
          continue;
        }
        line << ' ' << f.path << '=' << to_text(f.value);
        ++shown;
      }
      if (!options.fields.empty() && shown == 0) continue;  // none of the chosen fields
    } else {
      ++summary.undecoded;
      line << " (" << e->data.size() << " bytes, "
           << (type ? type->name + " that does not decode" : std::string("of no known type")) << ')';
    }
    out << line.str() << '\n';
    ++summary.printed;
  }
  for (std::size_t i = 0; i < channel_used.size(); ++i) {
    if (!channel_used[i]) summary.unused.push_back("--channel '" + options.channels[i] + "'");
  }
  for (std::size_t i = 0; i < field_used.size(); ++i) {
    if (!field_used[i]) summary.unused.push_back("--field '" + options.fields[i].text() + "'");
  }
  summary.damage = reader.problem();
  return summary;
}

}  // namespace mpcde::logs
