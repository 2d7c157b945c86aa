// Reading LCM log files (lcm-logger's format and the simulator's run.lcmlog) event by event, with
// a precise report of where a damaged or truncated file stops making sense.
#pragma once

#include <cstdint>
#include <fstream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace mpcde::logs {

struct LogEvent {
  int64_t eventnum = 0;
  int64_t utime = 0;  // timestamp field: wall time for lcm-logger, simulated time for run.lcmlog
  std::string channel;
  std::vector<uint8_t> data;
};

class LogReader {
 public:
  // Throws std::runtime_error if PATH cannot be opened.
  explicit LogReader(const std::string& path);

  // The next event, or nullopt at the end of the file or at the first damaged event; then
  // problem() says what was wrong and where ("" at a clean end).
  std::optional<LogEvent> next();
  const std::string& problem() const { return problem_; }
  int64_t events_read() const { return events_read_; }

 private:
  std::optional<LogEvent> fail(const std::string& what);

  std::string path_;
  std::ifstream in_;
  uint64_t offset_ = 0;
  int64_t events_read_ = 0;
  std::string problem_;
};

// Drone channels in a simulator log are "D<id>/<CHANNEL>", world channels "WORLD/<CHANNEL>".
// Returns CHANNEL if EVENT_CHANNEL belongs to PREFIX ("D2", "WORLD"), else nullopt.
std::optional<std::string> strip_prefix(const std::string& event_channel, const std::string& prefix);
// A run log's "D<id>/NAME": the drone id and NAME; any other channel: 0 and the channel as it is.
std::pair<int, std::string> drone_channel(const std::string& event_channel);

}  // namespace mpcde::logs
