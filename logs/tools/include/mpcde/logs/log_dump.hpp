// `mpcde-log dump`: a log's messages as text, one line per message with every field (or the
// chosen ones) decoded by name, for reading what a module received and sent at a given moment.
#pragma once

#include "mpcde/logs/message_fields.hpp"

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace mpcde::logs {

struct DumpOptions {
  // Shell patterns, matched against the channel as logged ("D2/TRACKS") and without its bus
  // prefix ("TRACKS": every drone's); empty: every channel.
  std::vector<std::string> channels;
  std::vector<FieldPattern> fields;    // empty: every field, up to max_fields
  std::optional<double> from_s, to_s;  // the log's timestamps, in seconds
  // Without --field, a message prints at most this many fields (an image has one per pixel).
  int max_fields = 200;
};

struct DumpSummary {
  int64_t printed = 0;
  int64_t undecoded = 0;  // of an unknown type or damaged: printed as their size and type
  std::vector<std::string> unused;  // channel and field patterns that matched nothing
  std::string damage;               // where the log stops making sense ("" at a clean end)
};

// Prints the messages of the log at PATH that OPTIONS select to OUT (with --field, only those
// that hold a chosen field). Throws std::runtime_error if the log cannot be opened.
DumpSummary dump_log(const std::string& path, const DumpOptions& options, std::ostream& out);

}  // namespace mpcde::logs
