// Comparing two logs channel by channel, message by message, decoded field by field (types with
// a place in message_fields.hpp's registry; other types byte by byte).
#pragma once

#include "mpcde/logs/message_fields.hpp"

#include <cstdint>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace mpcde::replay {

// Bad input to the diff: an unreadable or damaged log, a malformed option.
class DiffError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// --ignore CHANNEL or CHANNEL.FIELD; CHANNEL may be '*' (every channel).
struct IgnoreRule {
  std::string option;   // as given, for messages
  std::string channel;
  std::optional<logs::FieldPattern> field;  // nullopt: the whole channel
};
// --tolerance FIELD=ABS: numbers of matching fields (in every channel) may differ by ABS.
struct Tolerance {
  std::string option;
  logs::FieldPattern field;
  double abs;
};

// Both throw DiffError naming the option and what is wrong with it. A channel must be in the
// channel registry (a D<N>/ or WORLD/ prefix is allowed).
IgnoreRule parse_ignore(const std::string& option);
Tolerance parse_tolerance(const std::string& option);

struct DiffOptions {
  std::vector<IgnoreRule> ignore;
  std::vector<Tolerance> tolerances;
  std::vector<std::string> channels;  // compare only these (empty: every channel)
  int max_reported = 10;              // differences printed in full
};

struct Difference {
  std::string channel;
  int64_t index;   // message index within the channel
  int64_t utime;   // the reference message's utime field (its log timestamp if it has none)
  std::string field;
  std::string reference;
  std::string replayed;
};

struct ChannelSummary {
  std::string channel;
  int64_t reference_messages = 0;
  int64_t replayed_messages = 0;
  int64_t differing_messages = 0;  // among the messages both logs hold
  int64_t first_difference = -1;   // message index, -1 if none
  std::string type;                // decoded type, or "bytes"
  bool equal() const {
    return differing_messages == 0 && reference_messages == replayed_messages;
  }
};

struct DiffReport {
  std::vector<ChannelSummary> channels;
  std::vector<Difference> first;   // the first max_reported differences, in channel order
  int64_t total_differences = 0;
  std::vector<std::string> unused;  // options that matched no field or channel
  bool equal() const;
  void print(std::ostream& out) const;
};

// Throws DiffError if a log cannot be read or is damaged.
DiffReport diff_logs(const std::string& reference_path, const std::string& replayed_path,
                     const DiffOptions& options);

}  // namespace mpcde::replay
