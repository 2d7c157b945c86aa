// The deputy's YAML configuration: its name, where command logs go, and the commands it runs.
// Errors are ConfigError "FILE:LINE: key 'a.b': reason" (see mpcde/runtime/config.hpp).
#pragma once

#include "mpcde/procman/backoff.hpp"

#include <csignal>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::procman {

struct CommandSpec {
  std::string name;                        // unique within the deputy; also the log file's name
  std::string exec;                        // program: a path, or a name looked up in $PATH
  std::vector<std::string> args;           // arguments after the program name
  std::map<std::string, std::string> env;  // set on top of the deputy's environment
  std::string group;                       // "" when in no group
  int start_order = 0;                     // lower starts first; ties keep file order
  bool auto_start = true;
  bool auto_respawn = true;
  // An exit 0 nobody ordered is the command's work done (STOPPED), not a crash; the modules that
  // fly never finish, so by default any unordered exit is a crash.
  bool may_finish = false;
  BackoffSpec respawn_backoff;
  int stop_signal = SIGINT;
  double stop_grace_s = 3.0;               // after which the group gets SIGKILL
  // Liveness: a running command that publishes nothing on LIVENESS_CHANNEL of the deputy's bus
  // for LIVENESS_TIMEOUT_S (counted from its start, then from the last message) is hung: killed
  // (SIGKILL) and respawned as after a crash. No rule when the channel is empty.
  std::string liveness_channel;
  double liveness_timeout_s = 0;
};

struct DeputyConfig {
  std::string deputy;                      // the name orders and statuses use
  std::optional<std::string> log_dir;      // unset: default_log_dir()
  std::vector<CommandSpec> commands;       // in file order

  // Where command logs go when neither the file nor --log-dir says: logs/<deputy>.
  std::string default_log_dir() const { return "logs/" + deputy; }
};

DeputyConfig load_deputy_config(const std::string& path);
// Parses TEXT as if it were the content of a file called SOURCE_NAME.
DeputyConfig parse_deputy_config(const std::string& text, const std::string& source_name);

// "SIGINT" -> SIGINT for the signals a command may be stopped with; nullopt for any other name.
std::optional<int> stop_signal_from_name(const std::string& name);
// SIGINT -> "SIGINT" (and "SIG<number>" for a signal without a usual name).
std::string signal_name(int signal);

}  // namespace mpcde::procman
