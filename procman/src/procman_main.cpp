// mpcde-procman [--lcm-url URL | --drone N | --drones LIST] status|start|stop|restart|exit ...: the
// operator's side of procman. Orders go out on PROCMAN_ORDER; the deputies' PROCMAN_STATUS is the
// answer. With --drones, on every drone's bus at once, in one table. Exits 0 when a deputy
// answered on every bus, 1 when none did on some bus (or none knows the target), 2 on a bad
// command line or bus.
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
#include <memory>
#include <optional>
#include <thread>

namespace {

using namespace mpcde;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string url;
  int drone = 0;               // drone N's bus, if given
  std::vector<int> drones;     // every one of these drones' buses, if given
  int base_port = BusLayout{}.base_port;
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

  bool answered() const { return !deputy_.empty() && newest_.count(deputy_) > 0; }

  std::vector<procman_status_t> heard() const {
    std::vector<procman_status_t> statuses;
    for (const auto& [name, status] : newest_) statuses.push_back(status);
    return statuses;
  }

  // Says how many messages on the status channel were no status, if any.
  void report_rejected() const {
    if (rejected_ > 0) {
      std::cerr << "mpcde-procman: ignored " << rejected_ << " undecodable message(s) on "
                << channels::kProcmanStatus << " of " << bus_.url() << "\n";
    }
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

// One bus the CLI speaks on, with what its deputies answered.
struct Target {
  std::unique_ptr<Bus> bus;
  std::unique_ptr<StatusCollector> answers;
};

// Listens on every bus for WAIT_S seconds, or only until the named deputy has answered on each.
void listen(std::vector<Target>& targets, double wait_s) {
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(wait_s));
  while (Clock::now() < until) {
    if (std::all_of(targets.begin(), targets.end(), [](const Target& t) { return t.answers->answered(); })) return;
    bool any = false;
    for (Target& t : targets) {
      while (t.bus->handle_one(0)) any = true;
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// The statuses heard on every bus, in bus order; says on stderr which bus had no answer. False
// when one had none.
bool gather(const std::vector<Target>& targets, const Options& options, std::vector<procman_status_t>& heard) {
  bool everywhere = true;
  for (const Target& t : targets) {
    t.answers->report_rejected();
    const auto statuses = t.answers->heard();
    if (statuses.empty()) {
      const std::string who = options.deputy.empty() ? "no deputy answered"
                                                     : "deputy '" + options.deputy + "' did not answer";
      std::cerr << "mpcde-procman: " << who << " within " << options.wait_s << " s on " << t.bus->url()
                << " (is mpcde-deputy running on this bus?)\n";
      everywhere = false;
    }
    heard.insert(heard.end(), statuses.begin(), statuses.end());
  }
  return everywhere;
}

bool knows_target(const std::vector<procman_status_t>& statuses, const std::string& target) {
  for (const auto& status : statuses) {
    for (const auto& command : status.commands) {
      if (command.name == target || command.group == target) return true;
    }
  }
  return false;
}

std::vector<Target> open_targets(const std::vector<std::string>& urls, const Options& options,
                                 std::optional<int64_t> order_utime) {
  std::vector<Target> targets;
  for (const std::string& url : urls) {
    check_multicast_route(url);
    Target t;
    t.bus = std::make_unique<Bus>(url);
    t.answers = std::make_unique<StatusCollector>(*t.bus, options.deputy, order_utime);
    targets.push_back(std::move(t));
  }
  return targets;
}

int show_status(const std::vector<std::string>& urls, const Options& options) {
  std::vector<Target> targets = open_targets(urls, options, std::nullopt);
  listen(targets, options.wait_s);
  std::vector<procman_status_t> heard;
  const bool everywhere = gather(targets, options, heard);
  if (!heard.empty()) std::cout << procman::format_status_table(heard);
  return everywhere ? 0 : 1;
}

int send_order(const std::vector<std::string>& urls, const Options& options, int8_t action) {
  procman_order_t order{};
  order.utime = procman::wall_utime_now();
  order.deputy = options.deputy;
  order.action = action;
  order.target = options.target == "all" ? "" : options.target;
  // Subscribed before the order goes. Sent again every 0.2 s until the deputy named answers it by
  // its stamp on every bus (or, for every deputy, the whole wait): one lost datagram, order or
  // answer, is not a lost order; a deputy applies an order once however often it comes (it knows
  // it by its stamp).
  std::vector<Target> targets = open_targets(urls, options, order.utime);
  constexpr double kResendS = 0.2;
  const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(options.wait_s));
  for (auto now = Clock::now(); now < until; now = Clock::now()) {
    for (Target& t : targets) t.bus->lcm().publish(channels::kProcmanOrder, &order);
    listen(targets, std::min(kResendS, std::chrono::duration<double>(until - now).count()));
    if (!options.deputy.empty() &&
        std::all_of(targets.begin(), targets.end(), [](const Target& t) { return t.answers->answered(); })) {
      break;
    }
  }
  std::vector<procman_status_t> heard;
  const bool everywhere = gather(targets, options, heard);
  if (heard.empty()) return 1;
  if (action == procman_order_t::ACTION_EXIT) {
    for (const auto& status : heard) std::cout << "deputy '" << status.deputy << "': stopping every command and exiting\n";
    return everywhere ? 0 : 1;
  }
  if (!order.target.empty() && !knows_target(heard, order.target)) {
    std::cerr << "mpcde-procman: no deputy that answered has a command or group '" << order.target << "'\n";
    return 1;
  }
  std::cout << procman::format_status_table(heard);
  return everywhere ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"procman: shows and drives the commands of procman deputies", "mpcde-procman"};
  app.require_subcommand(1);
  app.fallthrough();  // --lcm-url also after the subcommand
  Options options;
  auto* url = app.add_option("--lcm-url", options.url, "bus URL (default: $LCM_DEFAULT_URL)");
  auto* drone = app.add_option("--drone", options.drone, "drone N's bus")->check(CLI::Range(1, 250));
  std::string drones_text;
  auto* drones = app.add_option("--drones", drones_text, "every one of these drones' buses, one table (1-6, 1,3,5)");
  url->excludes(drone)->excludes(drones);
  drone->excludes(drones);
  app.add_option("--base-port", options.base_port, "the world bus's port; drone N's is this + N (default 7670)")
      ->check(CLI::Range(1, 65535 - 250));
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
    if (!drones_text.empty()) options.drones = parse_drone_list(drones_text);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const BusError& e) {
    std::cerr << "mpcde-procman: --drones: " << e.what() << "\n";
    return 2;
  }

  try {
    BusLayout layout;
    layout.base_port = options.base_port;
    std::vector<std::string> urls;
    if (options.drone > 0) options.drones = {options.drone};
    for (int id : options.drones) urls.push_back(layout.drone_url(id));
    if (urls.empty()) urls.push_back(resolve_bus_url(options.url.empty() ? std::nullopt : std::optional(options.url)));
    for (const auto& [action, sub] : orders) {
      if (sub->parsed()) return send_order(urls, options, action);
    }
    return show_status(urls, options);  // the one subcommand left
  } catch (const std::exception& e) {
    std::cerr << "mpcde-procman: " << e.what() << "\n";
    return 2;
  }
}
