#include "child_process.hpp"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>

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

// Runs in the child, between fork() and exec: async-signal-safe calls only, because the deputy
// has other threads (LCM's) whose locks may be held at the moment of the fork.
[[noreturn]] void exec_in_child(char* const argv[], char* const envp[], int out_fd, int err_fd,
                                int exec_error_fd, pid_t deputy) {
  setpgid(0, 0);
  // A deputy killed outright takes its commands along rather than leaving them unsupervised.
  prctl(PR_SET_PDEATHSIG, SIGKILL);
  if (getppid() != deputy) _exit(127);  // it died before prctl()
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

SpawnedChild spawn_child(const CommandSpec& spec, const std::vector<std::string>& environment) {
  // Everything the child needs is allocated before fork(), see exec_in_child().
  std::vector<std::string> args = {spec.exec};
  args.insert(args.end(), spec.args.begin(), spec.args.end());
  std::vector<std::string> env = environment;
  const std::vector<char*> argv = c_strings(args);
  const std::vector<char*> envp = c_strings(env);
  Pipe out = make_pipe();
  Pipe err = make_pipe();
  // A successful exec closes it (O_CLOEXEC), so the read below sees its end; a failed one
  // writes errno into it.
  Pipe exec_error = make_pipe();

  const pid_t deputy = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw SpawnError(std::string("cannot fork: ") + std::strerror(errno));
  if (pid == 0) {
    exec_in_child(argv.data(), envp.data(), out.write.get(), err.write.get(), exec_error.write.get(),
                  deputy);
  }
  // The child does the same: whichever runs first, a signal to the group -pid reaches it.
  setpgid(pid, pid);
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
    throw SpawnError("cannot execute '" + spec.exec + "': " + std::strerror(child_errno));
  }
  set_nonblocking(out.read);
  set_nonblocking(err.read);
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

}  // namespace mpcde::procman
