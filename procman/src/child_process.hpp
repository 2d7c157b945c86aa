// Starting one command as a child process of the deputy: its own process group, stdin from
// /dev/null, stdout and stderr into pipes that the deputy reads.
#pragma once

#include "mpcde/procman/deputy_config.hpp"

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

struct SpawnedChild {
  int pid = 0;         // also the id of its process group
  UniqueFd stdout_fd;  // read ends, non-blocking
  UniqueFd stderr_fd;
};

// Starts SPEC with ENVIRONMENT ("KEY=VALUE" strings) as its whole environment. Returns once the
// program is executing; throws SpawnError with the reason when it cannot be.
SpawnedChild spawn_child(const CommandSpec& spec, const std::vector<std::string>& environment);

// This process's environment with OVERRIDES set on top, as "KEY=VALUE" strings.
std::vector<std::string> environment_with(const std::map<std::string, std::string>& overrides);

}  // namespace mpcde::procman
