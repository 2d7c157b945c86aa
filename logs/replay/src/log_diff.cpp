#include "mpcde/replay/log_diff.hpp"

#include "mpcde/logs/log_reader.hpp"
#include "mpcde/runtime/channels.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <unordered_map>

namespace mpcde::replay {
namespace {

using logs::Field;
using logs::Fields;
using logs::FieldValue;
using logs::LogEvent;
using logs::MessageType;
using logs::find_type;
using logs::fingerprint_of;
using logs::to_text;
using ChannelEvents = std::map<std::string, std::vector<LogEvent>>;

// The channel without a bus prefix of the simulator's log ("D2/TRACKS" -> "TRACKS").
std::string bare_channel(const std::string& channel) {
  const auto slash = channel.find('/');
  return slash == std::string::npos ? channel : channel.substr(slash + 1);
}

bool channel_matches(const std::string& wanted, const std::string& channel) {
  return wanted == "*" || wanted == channel ||
         (wanted.find('/') == std::string::npos && wanted == bare_channel(channel));
}

void check_channel(const std::string& channel, const std::string& option) {
  if (channel == "*") return;
  if (channel.empty() || !channels::find(bare_channel(channel))) {
    throw DiffError(option + ": unknown channel '" + channel +
                    "' (not in the channel registry; see `mpcde channels`)");
  }
}

ChannelEvents read_channels(const std::string& path) {
  std::optional<logs::LogReader> reader;
  try {
    reader.emplace(path);
  } catch (const std::exception& e) {
    throw DiffError(e.what());
  }
  ChannelEvents channels;
  while (auto event = reader->next()) channels[event->channel].push_back(std::move(*event));
  if (!reader->problem().empty()) throw DiffError(reader->problem());
  return channels;
}

double as_number(const FieldValue& v) {
  return std::holds_alternative<int64_t>(v) ? double(std::get<int64_t>(v)) : std::get<double>(v);
}

bool same_value(const FieldValue& a, const FieldValue& b, double tolerance) {
  const bool a_text = std::holds_alternative<std::string>(a);
  const bool b_text = std::holds_alternative<std::string>(b);
  if (a_text || b_text) return a == b;
  if (std::holds_alternative<int64_t>(a) && std::holds_alternative<int64_t>(b)) {
    // Exact below 2^53 is not enough for 64-bit ids: compare integers as integers.
    const int64_t x = std::get<int64_t>(a), y = std::get<int64_t>(b);
    return x == y || (tolerance > 0 && std::fabs(double(x) - double(y)) <= tolerance);
  }
  const double x = as_number(a), y = as_number(b);
  if (std::isnan(x) && std::isnan(y)) return true;  // the same behaviour: no value either time
  return x == y || std::fabs(x - y) <= tolerance;
}

std::string describe_bytes(const std::vector<uint8_t>& bytes) {
  const std::string size = std::to_string(bytes.size()) + " bytes";
  if (const MessageType* type = find_type(bytes)) {
    return type->name + (type->flatten(bytes) ? ", " : " that does not decode, ") + size;
  }
  const auto fingerprint = fingerprint_of(bytes);
  if (!fingerprint) return size;
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", (unsigned long long)*fingerprint);
  return "type 0x" + std::string(hex) + ", " + size;
}

std::optional<int64_t> utime_field(const Fields& fields) {
  for (const Field& f : fields) {
    if (f.path == "utime" && std::holds_alternative<int64_t>(f.value)) return std::get<int64_t>(f.value);
  }
  return std::nullopt;
}

class Comparer {
 public:
  Comparer(const DiffOptions& options, DiffReport& report)
      : options_(options),
        report_(report),
        ignore_used_(options.ignore.size(), false),
        tolerance_used_(options.tolerances.size(), false),
        channel_used_(options.channels.size(), false) {}

  bool selected(const std::string& channel) {
    if (options_.channels.empty()) return true;
    bool any = false;
    for (std::size_t i = 0; i < options_.channels.size(); ++i) {
      if (channel_matches(options_.channels[i], channel)) any = channel_used_[i] = true;
    }
    return any;
  }

  bool ignored(const std::string& channel, const std::string* path) {
    bool any = false;
    for (std::size_t i = 0; i < options_.ignore.size(); ++i) {
      const IgnoreRule& rule = options_.ignore[i];
      if (!channel_matches(rule.channel, channel)) continue;
      if (rule.field ? (path && rule.field->matches(*path)) : !path) any = ignore_used_[i] = true;
    }
    return any;
  }

  // Of the tolerances matching PATH, the largest.
  double tolerance(const std::string& path) {
    double tol = 0;
    for (std::size_t i = 0; i < options_.tolerances.size(); ++i) {
      if (!options_.tolerances[i].field.matches(path)) continue;
      tolerance_used_[i] = true;
      tol = std::max(tol, options_.tolerances[i].abs);
    }
    return tol;
  }

  void compare_channel(const std::string& channel, const std::vector<LogEvent>& ref,
                       const std::vector<LogEvent>& out) {
    ChannelSummary summary;
    summary.channel = channel;
    summary.reference_messages = int64_t(ref.size());
    summary.replayed_messages = int64_t(out.size());
    const std::vector<LogEvent>& some = ref.empty() ? out : ref;
    const MessageType* type = find_type(some.front().data);
    summary.type = type ? type->name : "bytes";
    const std::size_t common = std::min(ref.size(), out.size());
    for (std::size_t i = 0; i < common; ++i) {
      if (compare_message(channel, int64_t(i), ref[i], out[i])) {
        if (summary.differing_messages++ == 0) summary.first_difference = int64_t(i);
      }
    }
    if (ref.size() != out.size()) {
      const LogEvent& extra = (ref.size() > out.size() ? ref : out)[common];
      const MessageType* t = find_type(extra.data);
      const auto fields = t ? t->flatten(extra.data) : std::nullopt;
      add({channel, int64_t(common), fields ? utime_field(*fields).value_or(extra.utime) : extra.utime,
           "(message count)", std::to_string(ref.size()) + " messages",
           std::to_string(out.size()) + " messages"});
    }
    report_.channels.push_back(summary);
  }

  std::vector<std::string> unused() const {
    std::vector<std::string> names;
    for (std::size_t i = 0; i < ignore_used_.size(); ++i) {
      if (!ignore_used_[i]) names.push_back("--ignore " + options_.ignore[i].option);
    }
    for (std::size_t i = 0; i < tolerance_used_.size(); ++i) {
      if (!tolerance_used_[i]) names.push_back("--tolerance " + options_.tolerances[i].option);
    }
    for (std::size_t i = 0; i < channel_used_.size(); ++i) {
      if (!channel_used_[i]) names.push_back("--channel " + options_.channels[i]);
    }
    return names;
  }

 private:
  void add(Difference d) {
    if (int64_t(report_.first.size()) < int64_t(options_.max_reported)) {
      report_.first.push_back(std::move(d));
    }
    ++report_.total_differences;
  }

  // True if the two messages differ (outside what is ignored or tolerated).
  bool compare_message(const std::string& channel, int64_t index, const LogEvent& ref,
                       const LogEvent& out) {
    const MessageType* ref_type = find_type(ref.data);
    const MessageType* out_type = find_type(out.data);
    const auto ref_fields = ref_type ? ref_type->flatten(ref.data) : std::nullopt;
    const auto out_fields = out_type ? out_type->flatten(out.data) : std::nullopt;
    const int64_t utime = ref_fields ? utime_field(*ref_fields).value_or(ref.utime) : ref.utime;
    if (ref_fields && out_fields && ref_type == out_type) {
      return compare_fields(channel, index, utime, *ref_fields, *out_fields);
    }
    if (ref.data == out.data) return false;
    std::string where = "(encoded message)";
    if (ref.data.size() == out.data.size()) {
      const auto mismatch = std::mismatch(ref.data.begin(), ref.data.end(), out.data.begin());
      where = "(encoded message, first difference at byte " +
              std::to_string(mismatch.first - ref.data.begin()) + ")";
    }
    add({channel, index, utime, where, describe_bytes(ref.data), describe_bytes(out.data)});
    return true;
  }

  bool compare_fields(const std::string& channel, int64_t index, int64_t utime, const Fields& ref,
                      const Fields& out) {
    std::unordered_map<std::string, const FieldValue*> replayed;
    for (const Field& f : out) replayed.emplace(f.path, &f.value);
    bool differs = false;
    for (const Field& f : ref) {
      if (ignored(channel, &f.path)) continue;
      const auto it = replayed.find(f.path);
      if (it == replayed.end()) {
        add({channel, index, utime, f.path, to_text(f.value), "(absent)"});
        differs = true;
      } else if (!same_value(f.value, *it->second, tolerance(f.path))) {
        add({channel, index, utime, f.path, to_text(f.value), to_text(*it->second)});
        differs = true;
      }
    }
    std::set<std::string> in_reference;
    for (const Field& f : ref) in_reference.insert(f.path);
    for (const Field& f : out) {
      if (in_reference.count(f.path) || ignored(channel, &f.path)) continue;
      add({channel, index, utime, f.path, "(absent)", to_text(f.value)});
      differs = true;
    }
    return differs;
  }

  const DiffOptions& options_;
  DiffReport& report_;
  std::vector<bool> ignore_used_, tolerance_used_, channel_used_;
};

}  // namespace

namespace {

logs::FieldPattern field_pattern(const std::string& text, const std::string& source) {
  try {
    return logs::FieldPattern::parse(text, source);
  } catch (const std::invalid_argument& e) {
    throw DiffError(e.what());
  }
}

}  // namespace

IgnoreRule parse_ignore(const std::string& option) {
  const std::string source = "--ignore '" + option + "'";
  IgnoreRule rule;
  rule.option = option;
  const auto dot = option.find('.');
  rule.channel = option.substr(0, dot);
  check_channel(rule.channel, source);
  if (dot != std::string::npos) rule.field = field_pattern(option.substr(dot + 1), source);
  return rule;
}

Tolerance parse_tolerance(const std::string& option) {
  const std::string source = "--tolerance '" + option + "'";
  const auto eq = option.find('=');
  if (eq == std::string::npos) throw DiffError(source + ": expected FIELD=ABS");
  const std::string number = option.substr(eq + 1);
  double abs = 0;
  std::size_t used = 0;
  try {
    abs = std::stod(number, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (number.empty() || used != number.size() || !std::isfinite(abs) || abs < 0) {
    throw DiffError(source + ": '" + number + "' is not a finite, non-negative number");
  }
  return {option, field_pattern(option.substr(0, eq), source), abs};
}

bool DiffReport::equal() const {
  return std::all_of(channels.begin(), channels.end(),
                     [](const ChannelSummary& c) { return c.equal(); });
}

void DiffReport::print(std::ostream& out) const {
  if (!first.empty()) {
    out << "first differences (" << first.size() << " of " << total_differences << "):\n";
    for (const Difference& d : first) {
      out << "  " << d.channel << " #" << d.index << " (utime " << d.utime << ") " << d.field
          << ": reference " << d.reference << ", replayed " << d.replayed << "\n";
    }
  }
  int64_t differing = 0;
  for (const ChannelSummary& c : channels) {
    out << c.channel << " (" << c.type << "): ";
    if (c.reference_messages == c.replayed_messages) {
      out << c.reference_messages << " messages";
    } else {
      out << c.reference_messages << " messages in the reference, " << c.replayed_messages
          << " replayed";
    }
    if (c.differing_messages > 0) {
      out << ", " << c.differing_messages << " differ (the first: #" << c.first_difference << ")";
    }
    out << (c.equal() ? ": equal\n" : ": DIFFERENT\n");
    differing += c.equal() ? 0 : 1;
  }
  for (const std::string& u : unused) out << "note: " << u << " matched nothing\n";
  const char* noun = channels.size() == 1 ? " channel\n" : " channels\n";
  if (differing == 0) {
    out << "equal: " << channels.size() << noun;
  } else {
    out << "different: " << differing << " of " << channels.size() << noun;
  }
}

DiffReport diff_logs(const std::string& reference_path, const std::string& replayed_path,
                     const DiffOptions& options) {
  const ChannelEvents ref = read_channels(reference_path);
  const ChannelEvents out = read_channels(replayed_path);
  std::set<std::string> names;
  for (const auto& [name, events] : ref) names.insert(name);
  for (const auto& [name, events] : out) names.insert(name);

  DiffReport report;
  Comparer comparer(options, report);
  static const std::vector<LogEvent> none;
  for (const std::string& name : names) {
    if (!comparer.selected(name) || comparer.ignored(name, nullptr)) continue;
    const auto r = ref.find(name);
    const auto o = out.find(name);
    comparer.compare_channel(name, r == ref.end() ? none : r->second,
                             o == out.end() ? none : o->second);
  }
  report.unused = comparer.unused();
  return report;
}

}  // namespace mpcde::replay
