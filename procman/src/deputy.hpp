// The deputy: runs one config's commands and obeys procman orders, in a single poll() loop over
// the LCM socket, a signalfd (SIGCHLD, SIGINT, SIGTERM) and the pipes of the children's output.
#pragma once

#include "mpcde/procman/child_process.hpp"
#include "mpcde/procman/command_log.hpp"
#include "mpcde/procman/deputy_config.hpp"
#include "mpcde/procman/proc_usage.hpp"
#include "mpcde/procman/process_table.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/runtime/bus.hpp"

#include <spdlog/spdlog.h>

#include <deque>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::procman {

// Blocks SIGCHLD, SIGINT and SIGTERM and returns a signalfd that reads them. Call it before any
// thread exists: threads inherit the mask, and a signal that another thread may take (SIGCHLD's
// default is to drop it) never reaches the signalfd.
UniqueFd block_signals_into_fd();

class Deputy {
 public:
  // Creates LOG_DIR and opens the command logs there (std::runtime_error if it cannot), and
  // subscribes to orders on BUS. SIGNALS comes from block_signals_into_fd().
  Deputy(const DeputyConfig& config, const std::string& log_dir, Bus& bus, UniqueFd signals);
  Deputy(const Deputy&) = delete;
  Deputy& operator=(const Deputy&) = delete;

  // Starts the auto_start commands, then supervises until an EXIT order or SIGINT/SIGTERM has
  // stopped them all. Returns the exit code of the deputy.
  int run();

 private:
  struct OutputPipe {
    UniqueFd fd;
    std::size_t command;
    const char* stream;  // "stdout" or "stderr"
    LineSplitter lines;
    bool ended = false;
  };

  void wait_for_events();
  // Decodes an order itself (LCM's typed path would end the deputy on a decoder's exception):
  // what is not one is counted, logged and dropped.
  void on_order_bytes(const lcm::ReceiveBuffer* buffer, const std::string& channel);
  void on_order(const procman_order_t& order);
  static void on_sign_of_life(const lcm::ReceiveBuffer*, const std::string& channel, Deputy* self);
  void handle_signals();
  void reap_children();
  void perform(const Action& action);
  void spawn(std::size_t i);
  // Reads once from PIPE into its command's log; false when nothing was there (or at its end).
  bool read_output(OutputPipe& pipe);
  // Everything the pipes of command I (or of every command) hold now.
  void drain_output(std::optional<std::size_t> i);
  // Into the command's log, and the deputy's own (spdlog).
  void note(std::size_t i, spdlog::level::level_enum level, const std::string& text);
  // SAMPLE_USAGE: read CPU and RSS from /proc (once per status period, so that CPU % is over a
  // whole period; statuses sent on events repeat the last reading).
  void publish_status(bool sample_usage);

  std::string name_;
  Bus& bus_;
  int64_t orders_rejected_ = 0;  // undecodable PROCMAN_ORDER messages
  int64_t order_utime_ = 0;      // stamp of the newest order for this deputy (the answer's key)
  std::deque<procman_order_t> recent_orders_;  // applied lately: a resent copy is answered only
  UniqueFd signals_;
  ProcessTable table_;
  std::vector<CommandLog> logs_;                     // by table index
  std::vector<std::vector<std::string>> environments_;  // by table index
  std::vector<UsageMeter> usage_;                    // by table index
  std::vector<OutputPipe> pipes_;                    // may outlive their process briefly
  bool status_changed_ = true;
  Clock::time_point next_status_at_{};
};

}  // namespace mpcde::procman
