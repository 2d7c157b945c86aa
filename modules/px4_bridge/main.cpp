// mpcde-px4-bridge --drone N --mavlink URL: flies the drone's planner through a PX4 vehicle over
// MAVLink (README.md). The operator's side, to a running bridge: --go X,Y,Z repeats the drone's
// MISSION (the go) at 1 Hz until interrupted; --land sends the land command and exits. Both stamp
// their messages in the drone's clock, its newest ODOMETRY's.
#include <poll.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <csignal>
#include <iostream>
#include <optional>

#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/px4_bridge/px4_bridge_module.hpp"
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/memory.hpp"

namespace {

volatile std::sig_atomic_t stop_requested = 0;
void request_stop(int) {
  stop_requested = 1;
}

using Clock = std::chrono::steady_clock;
int64_t micros(Clock::duration d) {
  return std::chrono::duration_cast<std::chrono::microseconds>(d).count();
}

// The drone's clock as its bus shows it: the newest ODOMETRY's stamp.
class DroneClock {
 public:
  explicit DroneClock(mpcde::Bus& bus) : bus_(bus) {
    sub_ = bus.lcm().subscribeFunction(
        mpcde::channels::kOdometry,
        +[](const lcm::ReceiveBuffer* b, const std::string&, std::optional<int64_t>* out) {
          if (auto m = mpcde::decode_message<mpcde::odometry_t>(b->data, int(b->data_size))) *out = m->utime;
        },
        &utime_);
  }
  ~DroneClock() { bus_.lcm().unsubscribe(sub_); }
  // The newest stamp, waiting up to 3 s for the first; nullopt if none came.
  std::optional<int64_t> now() {
    const auto until = Clock::now() + std::chrono::seconds(3);
    while (bus_.handle_one(utime_ ? 0 : 100) || (!utime_ && Clock::now() < until)) {
    }
    return utime_;
  }

 private:
  mpcde::Bus& bus_;
  std::optional<int64_t> utime_;
  lcm::Subscription* sub_;
};

int no_clock(int drone_id) {
  std::cerr << "mpcde-px4-bridge: no ODOMETRY on drone " << drone_id
            << "'s bus in 3 s: is its bridge running?\n";
  return 1;
}

int send_land(mpcde::Bus& bus, int drone_id) {
  DroneClock clock(bus);
  const std::optional<int64_t> utime = clock.now();
  if (!utime) return no_clock(drone_id);
  mpcde::flight_command_t cmd{};
  cmd.utime = *utime;
  cmd.command = mpcde::flight_command_t::COMMAND_LAND;
  bus.lcm().publish(mpcde::channels::kFlightCommand, &cmd);
  std::cout << "land command sent to drone " << drone_id << "\n";
  return 0;
}

// MISSION at 1 Hz until interrupted (or the drone's clock stops), checked as every module checks it.
int send_mission(mpcde::Bus& bus, int drone_id, mpcde::mission_v3_t mission) {
  if (const std::string why = mpcde::mission_problem(mission); !why.empty()) {
    std::cerr << "mpcde-px4-bridge: the mission: " << why << "\n";
    return 2;
  }
  DroneClock clock(bus);
  std::optional<int64_t> last;
  for (int sent = 0; !stop_requested; ++sent) {
    const std::optional<int64_t> utime = clock.now();
    if (!utime) return no_clock(drone_id);
    if (last && *utime == *last) {
      std::cerr << "mpcde-px4-bridge: drone " << drone_id << "'s clock stopped: no ODOMETRY for a second\n";
      return 1;
    }
    last = utime;
    mission.utime = *utime;
    bus.lcm().publish(mpcde::channels::kMission, &mission);
    if (sent == 0)
      std::cout << "mission sent to drone " << drone_id << ", repeated every second (Ctrl-C ends it)\n";
    for (auto until = Clock::now() + std::chrono::seconds(1); Clock::now() < until && !stop_requested;) {
      bus.handle_one(100);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace mpcde;
  cpu_build::use_baseline_libm(argv);
  reuse_freed_memory();
  CLI::App app{"Flies the drone's planner through a PX4 vehicle over MAVLink offboard control.",
               "mpcde-px4-bridge"};
  int drone_id = 0;
  std::string url, params_file, mavlink_url;
  std::vector<std::string> overrides;
  bool print_params = false, land = false;
  std::vector<double> go, geofence;
  mission_v3_t mission{};
  mission.goal_tolerance_m = 0.5;
  mission.max_velocity_mps = 1;
  mission.max_acceleration_mps2 = 2;
  mission.max_yaw_rate_rad_s = 2;
  mission.swarm_clearance_m = 0.7;
  app.add_option("--drone", drone_id, "this drone's id")->check(CLI::Range(1, 250));
  app.add_option("--lcm-url", url, "bus URL (default: $LCM_DEFAULT_URL)");
  app.add_option(
      "--mavlink", mavlink_url,
      "the vehicle's link: udp://HOST:PORT, udp://:PORT (listen), serial:DEVICE[:BAUD] or /dev/...[:BAUD]");
  app.add_option("--params", params_file, "YAML parameter file");
  app.add_option("--set", overrides, "KEY=VALUE parameter override (repeatable)");
  app.add_flag("--print-params", print_params, "print the parameter table (Markdown) and exit");
  app.add_flag("--land", land, "send the running bridge of --drone the operator's land command, and exit");
  app.add_option("--go", go,
                 "X,Y,Z: the goal in W (m); repeat the drone's MISSION at 1 Hz (the go) until Ctrl-C")
      ->delimiter(',')
      ->expected(3);
  app.add_option("--goal-tolerance", mission.goal_tolerance_m, "with --go: arrival radius (m)");
  app.add_option("--max-vel", mission.max_velocity_mps, "with --go: speed limit (m/s)");
  app.add_option("--max-acc", mission.max_acceleration_mps2, "with --go: acceleration limit (m/s^2)");
  app.add_option("--max-yaw-rate", mission.max_yaw_rate_rad_s, "with --go: yaw-rate limit (rad/s)");
  app.add_option("--swarm-clearance", mission.swarm_clearance_m, "with --go: C_s (m)");
  app.add_option("--geofence", geofence, "with --go: MINX,MINY,MINZ,MAXX,MAXY,MAXZ in W (m)")
      ->delimiter(',')
      ->expected(6);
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
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
    if (land) return send_land(bus, drone_id);
    if (!go.empty()) {
      for (int k = 0; k < 3; ++k) mission.goal[k] = go[std::size_t(k)];
      mission.has_geofence = !geofence.empty();
      for (std::size_t k = 0; k < geofence.size(); ++k)
        (k < 3 ? mission.geofence_min : mission.geofence_max)[k % 3] = geofence[k];
      return send_mission(bus, drone_id, mission);
    }
    if (mavlink_url.empty()) throw ConfigError("px4_bridge: --mavlink is required");
    std::unique_ptr<mavlink::Link> link = mavlink::open_link(mavlink_url);
    std::optional<px4_bridge::Px4BridgeModule> module;
    module.emplace(ModuleContext{bus, drone_id}, params, *link);
    spdlog::info("[drone {} px4_bridge] bus {}, vehicle link {}", drone_id, bus_url, link->describe());
    module->publish_status();
    auto clock_moved = Clock::now(), status = Clock::now();
    int64_t module_utime = module->now_utime();
    while (!stop_requested) {
      pollfd fds[2] = {{bus.lcm().getFileno(), POLLIN, 0}, {link->fd(), POLLIN, 0}};
      ::poll(fds, link->fd() >= 0 ? 2 : 1, 20);
      if (fds[0].revents & POLLIN) bus.handle_one(0);
      module->poll_link();
      if (module->now_utime() != module_utime) {
        module_utime = module->now_utime();
        clock_moved = Clock::now();
      } else if (Clock::now() - clock_moved > std::chrono::milliseconds(200)) {
        // No stamp comes from a silent vehicle (heartbeats carry none): the watchdog lets the
        // failsafes see the time pass.
        module->clock_stalled_for(micros(Clock::now() - clock_moved));
      }
      if (Clock::now() - status > std::chrono::seconds(1)) {
        module->publish_status();
        status = Clock::now();
      }
      if (module->clock_reset_requested()) {
        spdlog::warn("[drone {} px4_bridge] the inputs' clock was reset: the bridge starts afresh", drone_id);
        module.reset();
        module.emplace(ModuleContext{bus, drone_id}, params, *link);
        module_utime = module->now_utime();
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "mpcde-px4-bridge: " << e.what() << "\n";
    return 2;
  }
}
