#include "mpcde/procman/proc_usage.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>

namespace mpcde::procman {
namespace {

std::optional<std::string> read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

std::optional<uint64_t> parse_stat_cpu_ticks(const std::string& stat_text) {
  const auto close = stat_text.rfind(')');
  if (close == std::string::npos) return std::nullopt;
  // After "pid (comm)" come state (field 3), ..., utime (14), stime (15).
  std::istringstream fields(stat_text.substr(close + 1));
  std::string skipped;
  for (int field = 3; field < 14; ++field) fields >> skipped;
  uint64_t utime = 0, stime = 0;
  if (!(fields >> utime >> stime)) return std::nullopt;
  return utime + stime;
}

std::optional<int64_t> parse_statm_resident_pages(const std::string& statm_text) {
  std::istringstream fields(statm_text);
  int64_t size = 0, resident = 0;
  if (!(fields >> size >> resident)) return std::nullopt;
  return resident;
}

std::optional<ProcSample> read_proc_sample(int pid) {
  const std::string dir = "/proc/" + std::to_string(pid) + "/";
  const auto stat = read_text(dir + "stat");
  const auto statm = read_text(dir + "statm");
  if (!stat || !statm) return std::nullopt;
  const auto ticks = parse_stat_cpu_ticks(*stat);
  const auto pages = parse_statm_resident_pages(*statm);
  if (!ticks || !pages) return std::nullopt;
  return ProcSample{*ticks, *pages * sysconf(_SC_PAGESIZE)};
}

void UsageMeter::sample(int pid, Clock::time_point now) {
  const auto s = pid > 0 ? read_proc_sample(pid) : std::nullopt;
  record(s ? pid : 0, s.value_or(ProcSample{}), now);
}

void UsageMeter::record(int pid, const ProcSample& s, Clock::time_point now) {
  const double elapsed_s = std::chrono::duration<double>(now - last_at_).count();
  if (pid != 0 && pid == pid_ && elapsed_s > 0 && s.cpu_ticks >= last_.cpu_ticks) {
    const double cpu_s = double(s.cpu_ticks - last_.cpu_ticks) / double(sysconf(_SC_CLK_TCK));
    cpu_percent_ = float(100.0 * cpu_s / elapsed_s);
  } else {
    cpu_percent_ = 0.0f;  // first sample of this process: no period to measure over yet
  }
  rss_bytes_ = pid != 0 ? s.rss_bytes : 0;
  pid_ = pid;
  last_ = s;
  last_at_ = now;
}

}  // namespace mpcde::procman
