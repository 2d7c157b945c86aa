#include "mpcde/procman/child_process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <thread>

extern char** environ;

namespace mpcde::procman {
namespace {

struct Pipe {
  UniqueFd read;
  UniqueFd write;
};

// Both ends close on exec; the child dup2()s the ends it keeps onto 0, 1 and 2.
Pipe make_pipe() {
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) {
    throw SpawnError(std::string("cannot create a pipe: ") + std::strerror(errno));
  }
  return {UniqueFd(fds[0]), UniqueFd(fds[1])};
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> pointers;
  for (auto& s : strings) pointers.push_back(s.data());
  pointers.push_back(nullptr);
  return pointers;
}

// Runs in the child, between fork() and exec: async-signal-safe calls only, because the parent
// has other threads (LCM's) whose locks may be held at the moment of the fork.
[[noreturn]] void exec_in_child(const ChildSpec& spec, char* const argv[], char* const envp[],
                                int out_fd, int err_fd, int exec_error_fd, pid_t parent) {
  if (spec.own_process_group) setpgid(0, 0);
  // A parent killed outright takes its children along rather than leaving them unsupervised.
  prctl(PR_SET_PDEATHSIG, spec.death_signal);
  if (getppid() != parent) _exit(127);  // it died before prctl()
  const int null_fd = open("/dev/null", O_RDONLY);
  dup2(null_fd, STDIN_FILENO);
  dup2(out_fd, STDOUT_FILENO);
  dup2(err_fd, STDERR_FILENO);
  // Descriptors the deputy's libraries opened without O_CLOEXEC (LCM's sockets) stay out.
  close_range(3, ~0U, CLOSE_RANGE_CLOEXEC);
  // A blocked or ignored signal stays so across exec: the deputy blocks some for its signalfd,
  // LCM ignores SIGPIPE, and a deputy started in the background of a script ignores SIGINT.
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  for (int s = 1; s < NSIG; ++s) signal(s, SIG_DFL);
  execvpe(argv[0], argv, envp);
  const int error = errno;
  (void)!write(exec_error_fd, &error, sizeof error);
  _exit(127);
}

void set_nonblocking(const UniqueFd& fd) {
  fcntl(fd.get(), F_SETFL, fcntl(fd.get(), F_GETFL) | O_NONBLOCK);
}

}  // namespace

UniqueFd& UniqueFd::operator=(UniqueFd&& other) noexcept {
  if (this != &other) {
    reset();
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

void UniqueFd::reset() {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
}

SpawnedChild spawn_child(const ChildSpec& spec) {
  if (spec.argv.empty()) throw SpawnError("no program to start");
  // Everything the child needs is allocated before fork(), see exec_in_child().
  std::vector<std::string> args = spec.argv;
  std::vector<std::string> env = spec.environment;
  const std::vector<char*> argv = c_strings(args);
  const std::vector<char*> envp = c_strings(env);
  Pipe out, err;
  if (spec.output == ChildSpec::Output::kPipes) {
    out = make_pipe();
    err = make_pipe();
  } else if (spec.output == ChildSpec::Output::kFile) {
    const int fd = open(spec.output_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) {
      throw SpawnError("cannot open '" + spec.output_path + "': " + std::strerror(errno));
    }
    out.write = UniqueFd(fd);
  }
  const bool inherit = spec.output == ChildSpec::Output::kInherit;
  const int out_fd = inherit ? STDOUT_FILENO : out.write.get();
  const int err_fd = inherit ? STDERR_FILENO : err.write.get() >= 0 ? err.write.get() : out_fd;
  // A successful exec closes it (O_CLOEXEC), so the read below sees its end; a failed one
  // writes errno into it.
  Pipe exec_error = make_pipe();

  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw SpawnError(std::string("cannot fork: ") + std::strerror(errno));
  if (pid == 0) {
    exec_in_child(spec, argv.data(), envp.data(), out_fd, err_fd, exec_error.write.get(), parent);
  }
  // The child does the same: whichever runs first, a signal to the group -pid reaches it.
  if (spec.own_process_group) setpgid(pid, pid);
  out.write.reset();
  err.write.reset();
  exec_error.write.reset();

  int child_errno = 0;
  ssize_t n;
  do {
    n = read(exec_error.read.get(), &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  if (n > 0) {
    waitpid(pid, nullptr, 0);
    throw SpawnError("cannot execute '" + spec.argv[0] + "': " + std::strerror(child_errno));
  }
  if (out.read.get() >= 0) set_nonblocking(out.read);
  if (err.read.get() >= 0) set_nonblocking(err.read);
  return {pid, std::move(out.read), std::move(err.read)};
}

std::vector<std::string> environment_with(const std::map<std::string, std::string>& overrides) {
  std::vector<std::string> env;
  for (char** entry = environ; *entry; ++entry) {
    const std::string text = *entry;
    if (!overrides.count(text.substr(0, text.find('=')))) env.push_back(text);
  }
  for (const auto& [key, value] : overrides) env.push_back(key + "=" + value);
  return env;
}

bool wait_for(pid_t pid, std::chrono::milliseconds timeout, int* exit_status) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  do {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      if (exit_status) *exit_status = status;
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  } while (std::chrono::steady_clock::now() < until);
  return false;
}

void stop(pid_t pid, int signal) {
  kill(pid, signal);
  if (!wait_for(pid, std::chrono::seconds(5))) {
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
  }
}

}  // namespace mpcde::procman
