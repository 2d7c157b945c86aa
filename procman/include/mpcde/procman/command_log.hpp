// Command logs: <log_dir>/<command>.log, one line per line of output,
//   2026-12-13T10:00:00.123Z stdout hello
// with the wall-clock time (UTC, ms) at which the deputy read it and the stream it came from:
// stdout, stderr, or "deputy" for the deputy's own notes on the command (start, exit, signals).
#pragma once

#include <chrono>
#include <cstddef>
#include <fstream>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mpcde::procman {

// Splits a byte stream into lines (without their '\n'). A line longer than kMaxLineBytes is cut
// there, so that a child printing without newlines cannot grow the buffer without bound.
class LineSplitter {
 public:
  static constexpr std::size_t kMaxLineBytes = 16 * 1024;

  // The lines that DATA completes.
  std::vector<std::string> feed(std::string_view data);
  // At the end of the stream: the last line if it had no '\n'.
  std::optional<std::string> finish();

 private:
  std::string partial_;
};

// "2026-12-13T10:00:00.123Z"
std::string iso8601_utc_ms(std::chrono::system_clock::time_point t);

class CommandLog {
 public:
  // Opens PATH for appending (the folder must exist); throws std::runtime_error if it cannot.
  explicit CommandLog(std::string path);

  // Writes "TIME STREAM TEXT" with the time now, and flushes, so that `tail -f` sees it.
  void write_line(std::string_view stream, std::string_view text);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
};

}  // namespace mpcde::procman
