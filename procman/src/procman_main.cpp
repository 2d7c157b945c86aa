// mpcde-procman [--lcm-url URL] status|start|stop|restart|exit ...: the operator's side of
// procman. Orders go out on PROCMAN_ORDER; the deputies' PROCMAN_STATUS is the answer. Exits 0 when
// a deputy answered, 1 when none did (or none knows the target), 2 on a bad command line or bus.
#include "mpcde/procman_status_t.hpp"
#include "mpcde/procman/status_table.hpp"
#include "mpcde/procman/wall_clock.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/decoding.hpp"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <map>
#include <optional>

namespace {

using namespace mpcde;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string url;
  std::string deputy;  // "" for every deputy
  double wait_s = 2.0;
  std::string target;  // a command, a group, or "all"
};

// The newest status of each deputy heard: of the named one only, if a name is given, and, when
// ORDER_UTIME is given, only the statuses that answer the order of that stamp.
class StatusCollector {
 public:
  StatusCollector(Bus& bus, std::string deputy, std::optional<int64_t> order_utime)
      : bus_(bus), deputy_(std::move(deputy)), order_utime_(order_utime) {
    bus_.lcm().subscribe(channels::kProcmanStatus, &StatusCollector::on_status, this);
  }

  // Listens for WAIT_S seconds, or only until the named deputy has answered.
  void listen(double wait_s) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(wait_s));
    for (auto now = Clock::now(); now < until; now = Clock::now()) {
      if (answered()) return;
      bus_.handle_one(int(std::chrono::ceil<std::chrono::milliseconds>(until - now).count()));
    }
    if (rejected_ > 0) {
      std::cerr << "mpcde-procman: ignored " << rejected_ << " undecodable message(s) on "
                << channels::kProcmanStatus << "\n";
    }
  }

  bool answered() const { return !deputy_.empty() && newest_.count(deputy_) > 0; }

  std::vector<procman_status_t> heard() const {
    std::vector<procman_status_t> statuses;
    for (const auto& [name, status] : newest_) statuses.push_back(status);
    return statuses;
  }

 private:
  // Decoded here, not by LCM's typed path (which would end the CLI on a decoder's exception);
  // what is not a status is counted and reported by listen().
  void on_status(const lcm::ReceiveBuffer* buffer, const std::string&) {
    const std::optional<procman_status_t> decoded =
        decode_message<procman_status_t>(buffer->data, int(buffer->data_size));
    if (!decoded) {
      ++rejected_;
      return;
    }
    const procman_status_t& status = *decoded;
    if ((order_utime_ && status.order_utime != *order_utime_) ||
        (!deputy_.empty() && status.deputy != deputy_)) {
      return;
    }
    auto& newest = newest_[status.deputy];
    if (status.utime >= newest.utime) newest = status;
  }

  Bus& bus_;
  std::string deputy_;
  std::optional<int64_t> order_utime_;
  std::map<std::string, procman_status_t> newest_;
  int64_t rejected_ = 0;
};

int no_answer(const Options& options, const std::string& bus_url) {
  const std::string who = options.deputy.empty() ? "no deputy answered"
                                                 : "deputy '" + options.deputy + "' did not answer";
  std::cerr << "mpcde-procman: " << who << " within " << options.wait_s << " s on " << bus_url
            << " (is mpcde-deputy running on this bus?)\n";
  return 1;
}

bool knows_target(const std::vector<procman_status_t>& statuses, const std::string& target) {
  for (const auto& status : statuses) {
    for (const auto& command : status.commands) {
      if (command.name == target || command.group == target) return true;
    }
  }
  return false;
}

int show_status(Bus& bus, const Options& options) {
  StatusCollector statuses(bus, options.deputy, std::nullopt);
  statuses.listen(options.wait_s);
  if (statuses.heard().empty()) return no_answer(options, bus.url());
  std::cout << procman::format_status_table(statuses.heard());
  return 0;
}

int send_order(Bus& bus, const Options& options, int8_t action) {
  procman_order_t order{};
  order.utime = procman::wall_utime_now();
  order.deputy = options.deputy;
  order.action = action;
  order.target = options.target == "all" ? "" : options.target;
  StatusCollector answers(bus, options.deputy, order.utime);  // subscribed before the order goes
  // Sent again every 0.2 s until the deputy named answers it by its stamp (or, for every deputy,
  // the whole wait): one lost datagram, order or answer, is not a lost order; the deputy applies
  // an order once however often it comes (it knows it by its stamp).
  constexpr double kResendS = 0.2;
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options.wait_s));
  for (auto now = Clock::now(); now < until; now = Clock::now()) {
    bus.lcm().publish(channels::kProcmanOrder, &order);
    answers.listen(std::min(kResendS, std::chrono::duration<double>(until - now).count()));
    if (!options.deputy.empty() && answers.answered()) break;
  }
  const auto heard = answers.heard();
  if (heard.empty()) return no_answer(options, bus.url());
  if (action == procman_order_t::ACTION_EXIT) {
    for (const auto& status : heard) std::cout << "deputy '" << status.deputy << "': stopping every command and exiting\n";
    return 0;
  }
  if (!order.target.empty() && !knows_target(heard, order.target)) {
    std::cerr << "mpcde-procman: no deputy that answered has a command or group '" << order.target << "'\n";
    return 1;
  }
  std::cout << procman::format_status_table(heard);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"procman: shows and drives the commands of procman deputies", "mpcde-procman"};
  app.require_subcommand(1);
  app.fallthrough();  // --lcm-url also after the subcommand
  Options options;
  app.add_option("--lcm-url", options.url, "bus URL (default: $LCM_DEFAULT_URL)");
  const auto add_listen_options = [&options](CLI::App* sub) {
    sub->add_option("--deputy", options.deputy, "only this deputy (default: every deputy on the bus)");
    sub->add_option("--wait", options.wait_s, "seconds to wait for deputies to answer (default 2)")
        ->check(CLI::PositiveNumber);
  };
  CLI::App* status = app.add_subcommand("status", "print the commands of every deputy that answers");
  add_listen_options(status);
  const std::pair<int8_t, CLI::App*> orders[] = {
      {procman_order_t::ACTION_START, app.add_subcommand("start", "start a command, a group or all")},
      {procman_order_t::ACTION_STOP, app.add_subcommand("stop", "stop a command, a group or all")},
      {procman_order_t::ACTION_RESTART, app.add_subcommand("restart", "restart a command, a group or all")},
      {procman_order_t::ACTION_EXIT, app.add_subcommand("exit", "stop everything and end the deputy")}};
  for (const auto& [action, sub] : orders) {
    if (action != procman_order_t::ACTION_EXIT) {
      sub->add_option("target", options.target, "a command or group name, or 'all'")->required();
    }
    add_listen_options(sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    const std::string bus_url =
        resolve_bus_url(options.url.empty() ? std::nullopt : std::optional(options.url));
    check_multicast_route(bus_url);
    Bus bus(bus_url);
    for (const auto& [action, sub] : orders) {
      if (sub->parsed()) return send_order(bus, options, action);
    }
    return show_status(bus, options);  // the one subcommand left
  } catch (const std::exception& e) {
    std::cerr << "mpcde-procman: " << e.what() << "\n";
    return 2;
  }
}
