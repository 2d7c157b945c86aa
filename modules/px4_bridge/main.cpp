// mpcde-px4-bridge --drone N --mavlink URL: flies the drone's planner through a PX4 vehicle over
// MAVLink (README.md). --land: the operator's land command to a running bridge, then exit.
#include "mpcde/odometry_t.hpp"
#include "mpcde/px4_bridge/px4_bridge_module.hpp"
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/decoding.hpp"

#include <CLI/CLI.hpp>
#include <poll.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <csignal>
#include <iostream>
#include <optional>

namespace {

volatile std::sig_atomic_t stop_requested = 0;
void request_stop(int) { stop_requested = 1; }

using Clock = std::chrono::steady_clock;
int64_t micros(Clock::duration d) { return std::chrono::duration_cast<std::chrono::microseconds>(d).count(); }

// The operator's land command, stamped in the drone's clock: its newest ODOMETRY's.
int send_land(mpcde::Bus& bus, int drone_id) {
  std::optional<int64_t> utime;
  auto sub = bus.lcm().subscribeFunction(
      mpcde::channels::kOdometry,
      +[](const lcm::ReceiveBuffer* b, const std::string&, std::optional<int64_t>* out) {
        if (auto m = mpcde::decode_message<mpcde::odometry_t>(b->data, int(b->data_size))) *out = m->utime;
      },
      &utime);
  const auto until = Clock::now() + std::chrono::seconds(3);
  while (!utime && Clock::now() < until) bus.handle_one(100);
  bus.lcm().unsubscribe(sub);
  if (!utime) {
    std::cerr << "mpcde-px4-bridge: no ODOMETRY on drone " << drone_id << "'s bus in 3 s: is its bridge running?\n";
    return 1;
  }
  mpcde::flight_command_t cmd{};
  cmd.utime = *utime;
  cmd.command = mpcde::flight_command_t::COMMAND_LAND;
  bus.lcm().publish(mpcde::channels::kFlightCommand, &cmd);
  std::cout << "land command sent to drone " << drone_id << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mpcde;
  CLI::App app{"Flies the drone's planner through a PX4 vehicle over MAVLink offboard control.",
               "mpcde-px4-bridge"};
  int drone_id = 0;
  std::string url, params_file, mavlink_url;
  std::vector<std::string> overrides;
  bool print_params = false, land = false;
  app.add_option("--drone", drone_id, "this drone's id")->check(CLI::Range(1, 250));
  app.add_option("--lcm-url", url, "bus URL (default: $LCM_DEFAULT_URL)");
  app.add_option("--mavlink", mavlink_url,
                 "the vehicle's link: udp://HOST:PORT, udp://:PORT (listen), serial:DEVICE[:BAUD] or /dev/...[:BAUD]");
  app.add_option("--params", params_file, "YAML parameter file");
  app.add_option("--set", overrides, "KEY=VALUE parameter override (repeatable)");
  app.add_flag("--print-params", print_params, "print the parameter table (Markdown) and exit");
  app.add_flag("--land", land, "send the running bridge of --drone the operator's land command, and exit");
  CLI11_PARSE(app, argc, argv);

  px4_bridge::Params params;
  ParamSet declared("px4_bridge");
  params.declare(declared);
  if (print_params) {
    std::cout << declared.markdown();
    return 0;
  }
  try {
    if (drone_id == 0) throw ConfigError("px4_bridge: --drone is required");
    if (!params_file.empty()) declared.load_file(params_file);
    for (const auto& o : overrides) declared.apply_override(o, "--set");
    const std::string bus_url = resolve_bus_url(url.empty() ? std::nullopt : std::optional(url));
    check_multicast_route(bus_url);
    Bus bus(bus_url);
    if (land) return send_land(bus, drone_id);
    if (mavlink_url.empty()) throw ConfigError("px4_bridge: --mavlink is required");
    std::unique_ptr<mavlink::Link> link = mavlink::open_link(mavlink_url);
    std::optional<px4_bridge::Px4BridgeModule> module;
    module.emplace(ModuleContext{bus, drone_id}, params, *link);
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    spdlog::info("[drone {} px4_bridge] bus {}, vehicle link {}", drone_id, bus_url, link->describe());
    module->publish_status();
    auto heard = Clock::now(), status = Clock::now();
    while (!stop_requested) {
      pollfd fds[2] = {{bus.lcm().getFileno(), POLLIN, 0}, {link->fd(), POLLIN, 0}};
      ::poll(fds, link->fd() >= 0 ? 2 : 1, 20);
      if (fds[0].revents & POLLIN) bus.handle_one(0);
      if (module->poll_link()) {
        heard = Clock::now();
      } else if (Clock::now() - heard > std::chrono::milliseconds(200)) {
        // No stamp comes from a silent vehicle: the watchdog lets the failsafes see the time pass.
        module->vehicle_silent_for(micros(Clock::now() - heard));
      }
      if (Clock::now() - status > std::chrono::seconds(1)) {
        module->publish_status();
        status = Clock::now();
      }
      if (module->clock_reset_requested()) {
        spdlog::warn("[drone {} px4_bridge] the inputs' clock was reset: the bridge starts afresh", drone_id);
        module.reset();
        module.emplace(ModuleContext{bus, drone_id}, params, *link);
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mpcde-px4-bridge: " << e.what() << "\n";
    return 2;
  }
}
