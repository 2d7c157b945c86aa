#include "deputy.hpp"

#include "mpcde/procman_status_t.hpp"
#include "mpcde/procman/wall_clock.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "mpcde/runtime/messages.hpp"

#include <poll.h>
#include <sys/signalfd.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <optional>
#include <set>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace mpcde::procman {
namespace {

constexpr auto kStatusPeriod = std::chrono::seconds(1);
constexpr std::size_t kReadChunkBytes = 64 * 1024;

std::string describe_exit(int wait_status) {
  if (WIFSIGNALED(wait_status)) return "killed by " + signal_name(WTERMSIG(wait_status));
  return "exited with code " + std::to_string(WEXITSTATUS(wait_status));
}

std::string command_line(const CommandSpec& spec) {
  std::string line = spec.exec;
  for (const auto& arg : spec.args) line += " " + arg;
  return line;
}

const char* action_name(int8_t action) {
  switch (action) {
    case procman_order_t::ACTION_START: return "start";
    case procman_order_t::ACTION_STOP: return "stop";
    case procman_order_t::ACTION_RESTART: return "restart";
    case procman_order_t::ACTION_EXIT: return "exit";
    default: return "unknown";
  }
}

// Children see the deputy's bus as their default one, unless their env says otherwise.
std::map<std::string, std::string> child_env(const CommandSpec& spec, const std::string& bus_url) {
  std::map<std::string, std::string> env = {{"LCM_DEFAULT_URL", bus_url}};
  for (const auto& [key, value] : spec.env) env[key] = value;
  return env;
}

}  // namespace

UniqueFd block_signals_into_fd() {
  sigset_t set;
  sigemptyset(&set);
  for (const int s : {SIGCHLD, SIGINT, SIGTERM}) sigaddset(&set, s);
  if (sigprocmask(SIG_BLOCK, &set, nullptr) != 0) {
    throw std::runtime_error(std::string("cannot block signals: ") + std::strerror(errno));
  }
  const int fd = signalfd(-1, &set, SFD_NONBLOCK | SFD_CLOEXEC);
  if (fd < 0) throw std::runtime_error(std::string("cannot create a signalfd: ") + std::strerror(errno));
  return UniqueFd(fd);
}

Deputy::Deputy(const DeputyConfig& config, const std::string& log_dir, Bus& bus, UniqueFd signals)
    : name_(config.deputy), bus_(bus), signals_(std::move(signals)), table_(config.commands) {
  std::error_code error;
  std::filesystem::create_directories(log_dir, error);
  if (error) throw std::runtime_error("cannot create the log folder '" + log_dir + "': " + error.message());
  for (std::size_t i = 0; i < table_.size(); ++i) {
    const CommandSpec& spec = table_.command(i).spec;
    logs_.emplace_back(log_dir + "/" + spec.name + ".log");
    environments_.push_back(environment_with(child_env(spec, bus.url())));
  }
  usage_.resize(table_.size());
  bus_.lcm().subscribe(channels::kProcmanOrder, &Deputy::on_order_bytes, this);
  std::set<std::string> liveness_channels;
  for (const CommandSpec& c : config.commands) {
    if (!c.liveness_channel.empty()) liveness_channels.insert(c.liveness_channel);
  }
  for (const std::string& channel : liveness_channels) {
    // Any message on it is a sign of life: the process that publishes it is not hung.
    bus_.lcm().subscribeFunction(channel, &Deputy::on_sign_of_life, this);
  }
}

int Deputy::run() {
  spdlog::info("deputy '{}': {} commands on {}", name_, table_.size(), bus_.url());
  table_.start_automatic();
  while (!table_.finished()) {
    const auto now = Clock::now();
    for (const Action& action : table_.take_actions(now)) perform(action);
    if (now >= next_status_at_) {
      publish_status(true);
      next_status_at_ = now + kStatusPeriod;
    } else if (status_changed_) {
      publish_status(false);
    }
    wait_for_events();
  }
  drain_output(std::nullopt);
  publish_status(true);
  spdlog::info("deputy '{}': every command stopped, exiting", name_);
  return 0;
}

void Deputy::wait_for_events() {
  std::vector<pollfd> fds = {{signals_.get(), POLLIN, 0}, {bus_.lcm().getFileno(), POLLIN, 0}};
  for (const OutputPipe& pipe : pipes_) fds.push_back({pipe.fd.get(), POLLIN, 0});

  auto wake_at = next_status_at_;
  if (const auto deadline = table_.next_deadline()) wake_at = std::min(wake_at, *deadline);
  const auto now = Clock::now();
  const int timeout_ms =
      wake_at <= now ? 0 : int(std::chrono::ceil<std::chrono::milliseconds>(wake_at - now).count());

  if (poll(fds.data(), fds.size(), timeout_ms) < 0) {
    if (errno == EINTR) return;
    throw std::runtime_error(std::string("poll failed: ") + std::strerror(errno));
  }
  // Output first: a child's last lines then reach its log before the note of its exit.
  for (std::size_t k = 0; k < pipes_.size(); ++k) {
    if (fds[k + 2].revents != 0) read_output(pipes_[k]);
  }
  if (fds[0].revents != 0) handle_signals();
  if (fds[1].revents != 0) bus_.drain();
  pipes_.erase(std::remove_if(pipes_.begin(), pipes_.end(), [](const OutputPipe& p) { return p.ended; }),
               pipes_.end());
}

void Deputy::on_order_bytes(const lcm::ReceiveBuffer* buffer, const std::string& channel) {
  const std::optional<procman_order_t> order =
      decode_message<procman_order_t>(buffer->data, int(buffer->data_size));
  if (!order) {
    ++orders_rejected_;
    spdlog::warn("order rejected: {} bytes on {} are not a procman_order_t ({} rejected so far)",
                 buffer->data_size, channel, orders_rejected_);
    return;
  }
  on_order(*order);
}

void Deputy::on_sign_of_life(const lcm::ReceiveBuffer*, const std::string& channel, Deputy* self) {
  self->table_.on_heard(channel, Clock::now());
}

void Deputy::on_order(const procman_order_t& order) {
  if (!order.deputy.empty() && order.deputy != name_) return;
  order_utime_ = order.utime;  // the status sent next answers it
  // The CLI resends an order until it is answered: a copy (same stamp, action and target) is
  // answered again, not applied again (a restart twice would restart twice).
  constexpr std::size_t kRecentOrders = 32;
  const bool copy = std::any_of(recent_orders_.begin(), recent_orders_.end(), [&](const procman_order_t& o) {
    return o.utime == order.utime && o.action == order.action && o.target == order.target;
  });
  if (copy) {
    status_changed_ = true;
    return;
  }
  recent_orders_.push_back(order);
  if (recent_orders_.size() > kRecentOrders) recent_orders_.pop_front();
  const std::string what = std::string(action_name(order.action)) + " '" +
                           (order.target.empty() ? "all" : order.target) + "'";
  switch (table_.apply(order, Clock::now())) {
    case OrderOutcome::kApplied:
      spdlog::info("order: {}", what);
      break;
    case OrderOutcome::kUnknownTarget:
      spdlog::warn("order ignored: {}: no command or group of that name", what);
      break;
    case OrderOutcome::kUnknownAction:
      spdlog::warn("order ignored: action {} is not one of start, stop, restart, exit", order.action);
      break;
    case OrderOutcome::kShuttingDown:
      spdlog::warn("order ignored: {}: the deputy is exiting", what);
      break;
  }
  status_changed_ = true;  // answer at once: the CLI waits for a status after its order
}

void Deputy::handle_signals() {
  signalfd_siginfo info;
  while (read(signals_.get(), &info, sizeof info) == sizeof info) {
    if (info.ssi_signo == SIGCHLD) continue;  // reaped below, however many were merged into one
    spdlog::info("deputy '{}': {}: stopping every command", name_, signal_name(int(info.ssi_signo)));
    table_.shut_down(Clock::now());
    status_changed_ = true;
  }
  reap_children();
}

void Deputy::reap_children() {
  int wait_status = 0;
  pid_t pid;
  while ((pid = waitpid(-1, &wait_status, WNOHANG)) > 0) {
    // A command is its whole process group: what its leader leaves behind (a shell's children)
    // goes with it, and the pipes those hold open reach their end.
    kill(-pid, SIGKILL);
    const auto i = table_.find_pid(pid);
    if (!i) continue;  // not a command: a spawn that failed is reaped where it failed
    drain_output(*i);
    const auto respawn_in_s = table_.on_exited(*i, wait_status, Clock::now());
    std::string text = describe_exit(wait_status);
    if (respawn_in_s) text += fmt::format("; respawn in {:.2f} s", *respawn_in_s);
    const bool crashed = table_.command(*i).state != process_status_t::STATE_STOPPED;
    note(*i, crashed ? spdlog::level::warn : spdlog::level::info, text);
    status_changed_ = true;
  }
}

void Deputy::perform(const Action& action) {
  const Command& command = table_.command(action.command);
  if (action.kind == Action::Kind::kSpawn) {
    spawn(action.command);
    return;
  }
  note(action.command, action.why.empty() ? spdlog::level::info : spdlog::level::warn,
       (action.why.empty() ? "" : action.why + ": ") + "sending " + signal_name(action.signal) +
           " to process group " + std::to_string(command.pid));
  if (kill(-command.pid, action.signal) != 0 && errno != ESRCH) {
    note(action.command, spdlog::level::err, std::string("cannot signal: ") + std::strerror(errno));
  }
}

void Deputy::spawn(std::size_t i) {
  const CommandSpec& spec = table_.command(i).spec;
  status_changed_ = true;
  try {
    ChildSpec child_spec;
    child_spec.argv = {spec.exec};
    child_spec.argv.insert(child_spec.argv.end(), spec.args.begin(), spec.args.end());
    child_spec.environment = environments_[i];
    SpawnedChild child = spawn_child(child_spec);
    table_.on_spawned(i, child.pid, Clock::now());
    usage_[i] = UsageMeter();
    pipes_.push_back({std::move(child.stdout_fd), i, "stdout", {}});
    pipes_.push_back({std::move(child.stderr_fd), i, "stderr", {}});
    note(i, spdlog::level::info, "started pid " + std::to_string(child.pid) + ": " + command_line(spec));
  } catch (const SpawnError& e) {
    table_.on_spawn_failed(i);
    note(i, spdlog::level::err, std::string(e.what()) + "; not retried");
  }
}

bool Deputy::read_output(OutputPipe& pipe) {
  if (pipe.ended) return false;
  char buffer[kReadChunkBytes];
  const ssize_t n = read(pipe.fd.get(), buffer, sizeof buffer);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return false;
  CommandLog& log = logs_[pipe.command];
  if (n > 0) {
    for (const auto& line : pipe.lines.feed({buffer, std::size_t(n)})) log.write_line(pipe.stream, line);
    return true;
  }
  // End of the stream (or a read error, which ends it just the same).
  if (const auto last = pipe.lines.finish()) log.write_line(pipe.stream, *last);
  pipe.fd.reset();
  pipe.ended = true;
  return false;
}

void Deputy::drain_output(std::optional<std::size_t> i) {
  for (OutputPipe& pipe : pipes_) {
    if (!i || pipe.command == *i) {
      while (read_output(pipe)) {
      }
    }
  }
}

void Deputy::note(std::size_t i, spdlog::level::level_enum level, const std::string& text) {
  logs_[i].write_line("deputy", text);
  spdlog::log(level, "[{}] {}", table_.command(i).spec.name, text);
}

void Deputy::publish_status(bool sample_usage) {
  const auto now = Clock::now();
  std::vector<process_status_t> commands;
  for (std::size_t i = 0; i < table_.size(); ++i) {
    process_status_t status = table_.status(i);
    if (sample_usage) usage_[i].sample(status.pid, now);
    if (status.pid != 0) {
      status.cpu_percent = usage_[i].cpu_percent();
      status.rss_bytes = usage_[i].rss_bytes();
    }
    commands.push_back(std::move(status));
  }
  procman_status_t msg{};
  msg.utime = wall_utime_now();
  msg.deputy = name_;
  msg.order_utime = order_utime_;
  msg.orders_rejected = orders_rejected_;
  set_array(msg.commands, msg.num_commands, std::move(commands));
  bus_.lcm().publish(channels::kProcmanStatus, &msg);
  status_changed_ = false;
}

}  // namespace mpcde::procman
