// CPU and memory use of a process, read from /proc: CPU % from the growth of utime+stime in
// /proc/PID/stat between two samples, RSS from /proc/PID/statm times the page size.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

namespace mpcde::procman {

struct ProcSample {
  uint64_t cpu_ticks = 0;  // utime + stime, in clock ticks (sysconf(_SC_CLK_TCK))
  int64_t rss_bytes = 0;
};

// utime + stime from the text of /proc/PID/stat; nullopt if it does not parse. The command name
// in it may hold spaces and parentheses, so the fields are counted from its closing ')'.
std::optional<uint64_t> parse_stat_cpu_ticks(const std::string& stat_text);
// The resident page count (second field) from the text of /proc/PID/statm.
std::optional<int64_t> parse_statm_resident_pages(const std::string& statm_text);
// Both files of PID; nullopt when the process is gone (or /proc unreadable).
std::optional<ProcSample> read_proc_sample(int pid);

// The use of one command's process, over the period between its last two samples.
class UsageMeter {
 public:
  using Clock = std::chrono::steady_clock;

  // Samples PID now (a pid of 0, or one that vanished, reads as no use).
  void sample(int pid, Clock::time_point now);
  // As sample(), with what was read given; a new PID starts a new measurement.
  void record(int pid, const ProcSample& s, Clock::time_point now);

  float cpu_percent() const { return cpu_percent_; }  // of one core
  int64_t rss_bytes() const { return rss_bytes_; }

 private:
  int pid_ = 0;
  ProcSample last_;
  Clock::time_point last_at_{};
  float cpu_percent_ = 0.0f;
  int64_t rss_bytes_ = 0;
};

}  // namespace mpcde::procman
