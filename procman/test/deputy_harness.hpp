// What the end-to-end tests need around the real binaries: a temporary folder, child processes
// that cannot outlive the test, and a view of the deputy's bus.
#pragma once

#include "mpcde/procman_status_t.hpp"

#include <lcm/lcm-cpp.hpp>

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace procman_test {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

std::string bus_url(int port);
std::string read_file(const std::string& path);

// A fresh folder under /tmp, removed with its content at the end of the test.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::string& path() const { return path_; }
  // Writes TEXT into the file NAME here; returns its path.
  std::string write(const std::string& name, const std::string& text) const;

 private:
  std::string path_;
};

// A child of the test with stdout and stderr into a file; SIGKILLed if still running at the end.
class Process {
 public:
  Process(const std::vector<std::string>& argv, std::string output_path);
  ~Process();
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  int pid() const { return pid_; }
  std::string output() const { return read_file(output_path_); }
  // Its exit code (negative: killed by that signal) if it ends within TIMEOUT.
  std::optional<int> wait(milliseconds timeout);

 private:
  int pid_ = 0;
  std::string output_path_;
  std::optional<int> exit_code_;
};

struct Finished {
  int exit_code;
  std::string output;  // stdout and stderr
};
// Runs ARGV to its end (failing the test if it takes longer than TIMEOUT), its output in OUTPUT_PATH.
Finished run(const std::vector<std::string>& argv, const std::string& output_path,
             milliseconds timeout = milliseconds(5000));

// The status of COMMAND in STATUS, or nullptr.
const mpcde::process_status_t* find(const mpcde::procman_status_t& status, const std::string& command);

// Listens to PROCMAN_STATUS and sends orders, on one bus.
class StatusWatcher {
 public:
  explicit StatusWatcher(const std::string& url);

  // The first status received from now on that satisfies PRED, if one comes within TIMEOUT.
  std::optional<mpcde::procman_status_t> wait_for(
      const std::function<bool(const mpcde::procman_status_t&)>& pred, milliseconds timeout);
  void send(int8_t action, const std::string& target);

 private:
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const mpcde::procman_status_t* status);

  lcm::LCM lcm_;
  std::optional<mpcde::procman_status_t> received_;
};

}  // namespace procman_test
