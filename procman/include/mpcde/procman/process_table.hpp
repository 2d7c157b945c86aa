// The deputy's commands and their state machine, without any system call: orders and process
// events go in, the actions the deputy must take (spawn, signal) come out. Time is passed in, so
// that tests can drive it with a fake clock.
//
//   STOPPED/FAILED --start--> (spawn) --> RUNNING --exit 0--> STOPPED
//   RUNNING --crash--> BACKOFF --wait over--> (spawn)      (auto_respawn; else FAILED)
//   RUNNING --stop--> STOPPING (stop signal; SIGKILL after the grace) --exit--> STOPPED
#pragma once

#include "mpcde/procman/backoff.hpp"
#include "mpcde/procman/deputy_config.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/process_status_t.hpp"

#include <chrono>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::procman {

using Clock = std::chrono::steady_clock;

// Something the deputy must do now for one command.
struct Action {
  enum class Kind { kSpawn, kSignal };
  Kind kind;
  std::size_t command;  // index into the table
  int signal = 0;       // kSignal: to send to the command's process group
  std::string why = "";  // for the command's log, where the action is not an order's
};

enum class OrderOutcome {
  kApplied,
  kUnknownTarget,   // no command or group of that name
  kUnknownAction,
  kShuttingDown,    // the deputy is exiting and starts nothing
};

struct Command {
  CommandSpec spec;
  int8_t state = process_status_t::STATE_STOPPED;
  int pid = 0;          // of the running process (its process group has the same id); 0 if none
  int exit_code = 0;    // of the last exit; negative: killed by that signal
  int restarts = 0;     // automatic respawns
  Backoff backoff;
  Clock::time_point started_at{};
  Clock::time_point respawn_at{};                  // BACKOFF: when the wait is over
  std::optional<Clock::time_point> kill_at;        // STOPPING: when the grace is over
  bool spawn_wanted = false;     // to spawn at the next take_actions()
  bool respawn_after_exit = false;  // a start or restart came while STOPPING
  int signal_wanted = 0;         // STOPPING: the stop signal, not sent yet
  Clock::time_point heard_at{};  // the newest message on its liveness channel
  bool hung = false;             // killed for silence; its exit is a crash
};

class ProcessTable {
 public:
  // Commands are kept in start order: start_order, then file order.
  explicit ProcessTable(const std::vector<CommandSpec>& commands);

  std::size_t size() const { return commands_.size(); }
  const Command& command(std::size_t i) const { return commands_.at(i); }
  std::optional<std::size_t> find_pid(int pid) const;

  // Indices, in start order, of what an order's TARGET names: "" every command, else the command
  // of that name, else every command of that group; empty when it names nothing.
  std::vector<std::size_t> select(const std::string& target) const;

  // Orders. They only record intent; take_actions() says what to do about it.
  void start_automatic();  // every auto_start command
  void start(std::size_t i);
  void stop(std::size_t i, Clock::time_point now);
  void restart(std::size_t i, Clock::time_point now);
  // Stops everything and refuses to start anything from now on.
  void shut_down(Clock::time_point now);
  OrderOutcome apply(const procman_order_t& order, Clock::time_point now);

  // Process events, reported by the deputy.
  void on_spawned(std::size_t i, int pid, Clock::time_point now);
  // The program could not be executed at all: no point in retrying it.
  void on_spawn_failed(std::size_t i);
  // A message on CHANNEL: a sign of life of the running commands whose liveness channel it is.
  void on_heard(const std::string& channel, Clock::time_point now);
  // WAIT_STATUS as waitpid() gave it. Returns the back-off wait when a respawn was scheduled.
  std::optional<double> on_exited(std::size_t i, int wait_status, Clock::time_point now);

  // What is due now: spawns (asked for, or after a back-off wait) in start order, stop signals,
  // and SIGKILL for commands past their stop grace or their liveness timeout. Each action is returned once; every kSpawn
  // must be answered with on_spawned() or on_spawn_failed() before the next call.
  std::vector<Action> take_actions(Clock::time_point now);
  // The earliest moment at which take_actions() will have something new to do by itself.
  std::optional<Clock::time_point> next_deadline() const;

  bool shutting_down() const { return shutting_down_; }
  // Shut down and no process left.
  bool finished() const;

  // This command's part of a procman_status_t (cpu_percent and rss_bytes left at 0).
  process_status_t status(std::size_t i) const;

 private:
  // When C, running under a liveness rule, counts as hung if it stays silent; nullopt: never.
  static std::optional<Clock::time_point> silence_deadline(const Command& c);

  std::vector<Command> commands_;
  bool shutting_down_ = false;
};

const char* state_name(int8_t state);

}  // namespace mpcde::procman
