#include "mpcde/procman/command_log.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace mpcde::procman {

std::vector<std::string> LineSplitter::feed(std::string_view data) {
  std::vector<std::string> lines;
  for (const char c : data) {
    if (c == '\n') {
      lines.push_back(std::move(partial_));
      partial_.clear();
      continue;
    }
    partial_.push_back(c);
    if (partial_.size() == kMaxLineBytes) {
      lines.push_back(std::move(partial_));
      partial_.clear();
    }
  }
  return lines;
}

std::optional<std::string> LineSplitter::finish() {
  if (partial_.empty()) return std::nullopt;
  std::string last = std::move(partial_);
  partial_.clear();
  return last;
}

std::string iso8601_utc_ms(std::chrono::system_clock::time_point t) {
  using namespace std::chrono;
  const auto ms = duration_cast<milliseconds>(t.time_since_epoch()).count();
  const std::time_t seconds = std::time_t(ms / 1000);
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  const std::size_t n = std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &utc);
  std::snprintf(text + n, sizeof text - n, ".%03dZ", int(ms % 1000));
  return text;
}

CommandLog::CommandLog(std::string path) : path_(std::move(path)), out_(path_, std::ios::app) {
  if (!out_) throw std::runtime_error(path_ + ": cannot open the log file: " + std::strerror(errno));
}

void CommandLog::write_line(std::string_view stream, std::string_view text) {
  out_ << iso8601_utc_ms(std::chrono::system_clock::now()) << ' ' << stream << ' ' << text << '\n';
  out_.flush();
}

}  // namespace mpcde::procman
