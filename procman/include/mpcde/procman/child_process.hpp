// Starting child processes, the one way every part of mpcde does: the deputy's commands (each in
// a process group of its own, stdout and stderr into pipes it reads) and the `mpcde` command's
// runs, deputies and loggers (output into a file). Either way stdin is /dev/null, no signal is
// blocked or ignored, no descriptor of the parent leaks, and the child dies with the thread that
// started it (PR_SET_PDEATHSIG): a parent killed outright leaves no child behind to write into
// folders and onto buses that the next run uses.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <csignal>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mpcde::procman {

// A file descriptor, closed when it goes out of scope.
class UniqueFd {
 public:
  UniqueFd() = default;
  explicit UniqueFd(int fd) : fd_(fd) {}
  UniqueFd(UniqueFd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  UniqueFd& operator=(UniqueFd&& other) noexcept;
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  ~UniqueFd() { reset(); }

  int get() const { return fd_; }
  void reset();

 private:
  int fd_ = -1;
};

class SpawnError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ChildSpec {
  std::vector<std::string> argv;         // argv[0]: a path, or a name looked up in $PATH
  std::vector<std::string> environment;  // its whole environment, "KEY=VALUE" strings
  // Where its stdout and stderr go: into pipes (SpawnedChild's read ends), both into
  // output_path (truncated first), or where the parent's go.
  enum class Output { kPipes, kFile, kInherit };
  Output output = Output::kPipes;
  std::string output_path;
  int death_signal = SIGKILL;      // what it gets when the thread that started it dies
  bool own_process_group = true;   // a group of its own (signal it all as -pid), or the parent's
};

struct SpawnedChild {
  pid_t pid = 0;       // with own_process_group also the id of its group
  UniqueFd stdout_fd;  // read ends, non-blocking; empty when the output goes into a file
  UniqueFd stderr_fd;
};

// Starts SPEC. Returns once the program is executing; throws SpawnError with the reason when it
// cannot be.
SpawnedChild spawn_child(const ChildSpec& spec);

// This process's environment with OVERRIDES set on top, as "KEY=VALUE" strings.
std::vector<std::string> environment_with(const std::map<std::string, std::string>& overrides = {});

// Waits up to TIMEOUT for PID to exit; true if it did (its status in *EXIT_STATUS, if given).
bool wait_for(pid_t pid, std::chrono::milliseconds timeout, int* exit_status = nullptr);

// Sends SIGNAL to PID, waits 5 s, then SIGKILL.
void stop(pid_t pid, int signal);

}  // namespace mpcde::procman
