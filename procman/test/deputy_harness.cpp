#include "deputy_harness.hpp"

#include "mpcde/procman_order_t.hpp"
#include "mpcde/runtime/channels.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace procman_test {

std::string bus_url(int port) { return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0"; }

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TempDir::TempDir() {
  std::string pattern = "/tmp/mpcde-procman-test-XXXXXX";
  if (!mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  std::filesystem::remove_all(path_, ignored);
}

std::string TempDir::write(const std::string& name, const std::string& text) const {
  const std::string file = path_ + "/" + name;
  std::ofstream(file) << text;
  return file;
}

Process::Process(const std::vector<std::string>& argv, std::string output_path)
    : output_path_(std::move(output_path)) {
  std::vector<std::string> args = argv;
  std::vector<char*> pointers;
  for (auto& a : args) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, output_path_.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  const int rc = posix_spawn(&pid_, pointers[0], &actions, nullptr, pointers.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + argv[0]);
}

Process::~Process() {
  if (exit_code_) return;
  kill(pid_, SIGKILL);
  waitpid(pid_, nullptr, 0);
}

std::optional<int> Process::wait(milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (!exit_code_) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      exit_code_ = WIFSIGNALED(status) ? -WTERMSIG(status) : WEXITSTATUS(status);
    } else if (Clock::now() >= until) {
      break;
    } else {
      std::this_thread::sleep_for(milliseconds(10));
    }
  }
  return exit_code_;
}

Finished run(const std::vector<std::string>& argv, const std::string& output_path, milliseconds timeout) {
  Process process(argv, output_path);
  const auto exit_code = process.wait(timeout);
  EXPECT_TRUE(exit_code) << argv[0] << " did not end within " << timeout.count() << " ms";
  return {exit_code.value_or(-SIGKILL), process.output()};
}

const mpcde::process_status_t* find(const mpcde::procman_status_t& status, const std::string& command) {
  for (const auto& c : status.commands) {
    if (c.name == command) return &c;
  }
  return nullptr;
}

StatusWatcher::StatusWatcher(const std::string& url) : lcm_(url) {
  if (!lcm_.good()) throw std::runtime_error("cannot open LCM bus " + url);
  lcm_.subscribe(mpcde::channels::kProcmanStatus, &StatusWatcher::on_status, this);
}

std::optional<mpcde::procman_status_t> StatusWatcher::wait_for(
    const std::function<bool(const mpcde::procman_status_t&)>& pred, milliseconds timeout) {
  const auto until = Clock::now() + timeout;
  for (auto now = Clock::now(); now < until; now = Clock::now()) {
    received_.reset();
    lcm_.handleTimeout(int(std::chrono::ceil<milliseconds>(until - now).count()));
    if (received_ && pred(*received_)) return received_;
  }
  return std::nullopt;
}

void StatusWatcher::send(int8_t action, const std::string& target) {
  mpcde::procman_order_t order{};
  order.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                    std::chrono::system_clock::now().time_since_epoch())
                    .count();
  order.action = action;
  order.target = target;
  lcm_.publish(mpcde::channels::kProcmanOrder, &order);
}

void StatusWatcher::on_status(const lcm::ReceiveBuffer*, const std::string&,
                              const mpcde::procman_status_t* status) {
  received_ = *status;
}

}  // namespace procman_test
