#include "mpcde/procman/process_table.hpp"

#include <sys/wait.h>

#include <algorithm>
#include <csignal>

namespace mpcde::procman {
namespace {

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

int exit_code_of(int wait_status) {
  if (WIFSIGNALED(wait_status)) return -WTERMSIG(wait_status);
  return WEXITSTATUS(wait_status);
}

}  // namespace

ProcessTable::ProcessTable(const std::vector<CommandSpec>& commands) {
  for (const auto& spec : commands) {
    Command c;
    c.spec = spec;
    c.backoff = Backoff(spec.respawn_backoff);
    commands_.push_back(std::move(c));
  }
  std::stable_sort(commands_.begin(), commands_.end(), [](const Command& a, const Command& b) {
    return a.spec.start_order < b.spec.start_order;
  });
}

std::optional<std::size_t> ProcessTable::find_pid(int pid) const {
  for (std::size_t i = 0; i < commands_.size(); ++i) {
    if (pid > 0 && commands_[i].pid == pid) return i;
  }
  return std::nullopt;
}

std::vector<std::size_t> ProcessTable::select(const std::string& target) const {
  std::vector<std::size_t> all, in_group;
  for (std::size_t i = 0; i < commands_.size(); ++i) {
    const CommandSpec& spec = commands_[i].spec;
    if (spec.name == target) return {i};
    if (spec.group == target) in_group.push_back(i);
    all.push_back(i);
  }
  return target.empty() ? all : in_group;
}

void ProcessTable::start_automatic() {
  for (std::size_t i = 0; i < commands_.size(); ++i) {
    if (commands_[i].spec.auto_start) start(i);
  }
}

void ProcessTable::start(std::size_t i) {
  Command& c = commands_.at(i);
  if (shutting_down_) return;
  switch (c.state) {
    case process_status_t::STATE_RUNNING:
      return;
    case process_status_t::STATE_STOPPING:
      c.respawn_after_exit = true;
      return;
    default:  // STOPPED, FAILED, BACKOFF: now, and an operator's start forgives earlier crashes
      c.spawn_wanted = true;
      c.backoff.reset();
  }
}

void ProcessTable::stop(std::size_t i, Clock::time_point now) {
  Command& c = commands_.at(i);
  c.spawn_wanted = false;
  c.respawn_after_exit = false;
  if (c.state == process_status_t::STATE_RUNNING) {
    c.state = process_status_t::STATE_STOPPING;
    c.signal_wanted = c.spec.stop_signal;
    c.kill_at = now + seconds(c.spec.stop_grace_s);
  } else if (c.state == process_status_t::STATE_BACKOFF) {
    c.state = process_status_t::STATE_STOPPED;
  }
}

void ProcessTable::restart(std::size_t i, Clock::time_point now) {
  Command& c = commands_.at(i);
  if (shutting_down_) return;
  if (c.state == process_status_t::STATE_RUNNING) stop(i, now);
  if (c.state == process_status_t::STATE_STOPPING) {
    c.respawn_after_exit = true;
  } else {
    start(i);
  }
}

void ProcessTable::shut_down(Clock::time_point now) {
  shutting_down_ = true;
  for (std::size_t i = 0; i < commands_.size(); ++i) stop(i, now);
}

OrderOutcome ProcessTable::apply(const procman_order_t& order, Clock::time_point now) {
  if (order.action == procman_order_t::ACTION_EXIT) {
    shut_down(now);
    return OrderOutcome::kApplied;
  }
  if (order.action != procman_order_t::ACTION_START && order.action != procman_order_t::ACTION_STOP &&
      order.action != procman_order_t::ACTION_RESTART) {
    return OrderOutcome::kUnknownAction;
  }
  if (shutting_down_ && order.action != procman_order_t::ACTION_STOP) return OrderOutcome::kShuttingDown;
  const auto targets = select(order.target);
  if (targets.empty()) return OrderOutcome::kUnknownTarget;
  for (const std::size_t i : targets) {
    if (order.action == procman_order_t::ACTION_START) start(i);
    if (order.action == procman_order_t::ACTION_STOP) stop(i, now);
    if (order.action == procman_order_t::ACTION_RESTART) restart(i, now);
  }
  return OrderOutcome::kApplied;
}

void ProcessTable::on_spawned(std::size_t i, int pid, Clock::time_point now) {
  Command& c = commands_.at(i);
  c.state = process_status_t::STATE_RUNNING;
  c.pid = pid;
  c.started_at = now;
  c.heard_at = now;
  c.hung = false;
}

void ProcessTable::on_heard(const std::string& channel, Clock::time_point now) {
  for (Command& c : commands_) {
    if (c.state == process_status_t::STATE_RUNNING && c.spec.liveness_channel == channel) c.heard_at = now;
  }
}

std::optional<Clock::time_point> ProcessTable::silence_deadline(const Command& c) {
  if (c.spec.liveness_channel.empty() || c.state != process_status_t::STATE_RUNNING || c.hung) {
    return std::nullopt;
  }
  return c.heard_at + std::chrono::duration_cast<Clock::duration>(
                          std::chrono::duration<double>(c.spec.liveness_timeout_s));
}

void ProcessTable::on_spawn_failed(std::size_t i) {
  Command& c = commands_.at(i);
  c.state = process_status_t::STATE_FAILED;
  c.pid = 0;
  c.exit_code = 127;  // the shell's "cannot execute"
}

std::optional<double> ProcessTable::on_exited(std::size_t i, int wait_status, Clock::time_point now) {
  Command& c = commands_.at(i);
  const bool was_stopping = c.state == process_status_t::STATE_STOPPING;
  c.pid = 0;
  c.exit_code = exit_code_of(wait_status);
  c.kill_at.reset();
  c.signal_wanted = 0;
  if (was_stopping || (c.exit_code == 0 && c.spec.may_finish)) {
    // Asked to stop, or finished its work: neither is a crash.
    c.state = process_status_t::STATE_STOPPED;
    if (c.respawn_after_exit) {
      c.respawn_after_exit = false;
      start(i);
    }
    return std::nullopt;
  }
  if (!c.spec.auto_respawn) {
    c.state = process_status_t::STATE_FAILED;
    return std::nullopt;
  }
  const double ran_s = std::chrono::duration<double>(now - c.started_at).count();
  const double delay_s = c.backoff.next_delay(ran_s);
  c.state = process_status_t::STATE_BACKOFF;
  c.respawn_at = now + seconds(delay_s);
  return delay_s;
}

std::vector<Action> ProcessTable::take_actions(Clock::time_point now) {
  std::vector<Action> actions;
  for (std::size_t i = 0; i < commands_.size(); ++i) {
    Command& c = commands_[i];
    if (c.spawn_wanted) {
      c.spawn_wanted = false;
      actions.push_back({Action::Kind::kSpawn, i});
    } else if (c.state == process_status_t::STATE_BACKOFF && now >= c.respawn_at) {
      ++c.restarts;
      actions.push_back({Action::Kind::kSpawn, i});
    }
    if (const auto deadline = silence_deadline(c); deadline && now >= *deadline) {
      // Hung (a process that handles nothing may not handle a stop signal either): killed, and
      // its exit is a crash, so it is respawned after the back-off.
      c.hung = true;
      actions.push_back({Action::Kind::kSignal, i, SIGKILL,
                         "nothing on " + c.spec.liveness_channel + " for " +
                             std::to_string(c.spec.liveness_timeout_s) + " s: hung"});
    }
    if (c.state != process_status_t::STATE_STOPPING) continue;
    if (c.signal_wanted != 0) {
      actions.push_back({Action::Kind::kSignal, i, c.signal_wanted});
      c.signal_wanted = 0;
    }
    if (c.kill_at && now >= *c.kill_at) {
      actions.push_back({Action::Kind::kSignal, i, SIGKILL});
      c.kill_at.reset();
    }
  }
  return actions;
}

std::optional<Clock::time_point> ProcessTable::next_deadline() const {
  std::optional<Clock::time_point> earliest;
  const auto consider = [&earliest](Clock::time_point t) {
    if (!earliest || t < *earliest) earliest = t;
  };
  for (const Command& c : commands_) {
    if (c.spawn_wanted || c.signal_wanted != 0) consider(Clock::time_point::min());
    if (c.state == process_status_t::STATE_BACKOFF) consider(c.respawn_at);
    if (c.kill_at) consider(*c.kill_at);
    if (const auto deadline = silence_deadline(c)) consider(*deadline);
  }
  return earliest;
}

bool ProcessTable::finished() const {
  return shutting_down_ &&
         std::none_of(commands_.begin(), commands_.end(), [](const Command& c) { return c.pid != 0; });
}

process_status_t ProcessTable::status(std::size_t i) const {
  const Command& c = commands_.at(i);
  process_status_t s{};
  s.name = c.spec.name;
  s.group = c.spec.group;
  s.state = c.state;
  s.pid = c.pid;
  s.exit_code = c.exit_code;
  s.restarts = c.restarts;
  return s;
}

const char* state_name(int8_t state) {
  switch (state) {
    case process_status_t::STATE_STOPPED: return "STOPPED";
    case process_status_t::STATE_RUNNING: return "RUNNING";
    case process_status_t::STATE_BACKOFF: return "BACKOFF";
    case process_status_t::STATE_STOPPING: return "STOPPING";
    case process_status_t::STATE_FAILED: return "FAILED";
    default: return "UNKNOWN";
  }
}

}  // namespace mpcde::procman
