#include "live_launcher.hpp"

#include "children.hpp"

#include "mpcde/procman/wall_clock.hpp"
#include "mpcde/procman_order_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/sim/drone_stack.hpp"

#include <spdlog/spdlog.h>
#include <yaml-cpp/yaml.h>
#include <lcm/lcm-cpp.hpp>

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <memory>
#include <set>
#include <filesystem>
#include <fstream>
#include <thread>

namespace mpcde::sim {
namespace {

namespace fs = std::filesystem;
// Seconds without a module's status after which its deputy takes it for hung.
constexpr double kModuleLivenessTimeoutS = 5.0;

std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y%m%d-%H%M%S", std::localtime(&t));
  return text;
}

// Drone ID's processes: its pilot's modules, and the PX4 bridge to the simulator's test vehicle
// when it flies through one (bridge: mavlink).
struct LiveModule {
  std::string name, executable;
  std::vector<std::string> extra_args;
};
std::vector<LiveModule> live_stack(const Scenario& scenario, int id, const BusLayout& layout) {
  std::vector<LiveModule> out;
  for (const StackModule& m : drone_stack(scenario.pilot)) out.push_back({m.name, m.executable, {}});
  const auto drone = std::find_if(scenario.drones.begin(), scenario.drones.end(), [&](const DroneSpec& d) { return d.id == id; });
  if (drone != scenario.drones.end() && drone->via_mavlink()) {
    out.push_back({kPx4BridgeModule, kPx4BridgeExecutable,
                   {"--mavlink", "udp://127.0.0.1:" + std::to_string(layout.mavlink_port(id))}});
  }
  return out;
}

// The deputy config that runs drone ID's modules on its bus.
void write_deputy_config(const fs::path& path, const Scenario& scenario, int id,
                         const std::string& url, const fs::path& bin_dir, const BusLayout& layout) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "deputy" << YAML::Value << "drone" + std::to_string(id);
  out << YAML::Key << "commands" << YAML::Value << YAML::BeginSeq;
  int order = 0;
  for (const LiveModule& m : live_stack(scenario, id, layout)) {
    std::vector<std::string> args = {"--drone", std::to_string(id)};
    args.insert(args.end(), m.extra_args.begin(), m.extra_args.end());
    const auto params = scenario.module_params.find(m.name);
    if (params != scenario.module_params.end()) {
      const fs::path file = path.parent_path() / (m.name + ".params.yaml");
      std::ofstream(file) << params->second << "\n";
      args.insert(args.end(), {"--params", file.string()});
    }
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << m.name;
    out << YAML::Key << "exec" << YAML::Value << (bin_dir / m.executable).string();
    out << YAML::Key << "args" << YAML::Value << YAML::Flow << args;
    out << YAML::Key << "env" << YAML::Value << YAML::BeginMap << YAML::Key << "LCM_DEFAULT_URL"
        << YAML::Value << url << YAML::EndMap;
    out << YAML::Key << "group" << YAML::Value << "modules";
    out << YAML::Key << "start_order" << YAML::Value << order++;
    // A module publishes its status at least once a wall-clock second (module_main): five
    // silent seconds mean it hangs, and its deputy kills and respawns it.
    out << YAML::Key << "liveness" << YAML::Value << YAML::BeginMap << YAML::Key << "channel"
        << YAML::Value << channels::status_channel(m.name) << YAML::Key << "timeout_s"
        << YAML::Value << kModuleLivenessTimeoutS << YAML::EndMap;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  std::ofstream(path) << out.c_str() << "\n";
}

void order_exit(const std::string& url) {
  lcm::LCM bus(url);
  procman_order_t order{};
  order.utime = procman::wall_utime_now();
  order.action = procman_order_t::ACTION_EXIT;
  // Repeated: udpm gives no delivery guarantee.
  for (int i = 0; i < 3; ++i) {
    bus.publish(channels::kProcmanOrder, &order);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

// Listens, from before the deputies start, for every module of every drone to say it is
// subscribed (its first STATUS_<MODULE>, which module_main publishes at start).
class Readiness {
 public:
  Readiness(const Scenario& scenario, const BusLayout& layout) : scenario_(scenario) {
    for (const DroneSpec& d : scenario.drones) {
      buses_.push_back(std::make_unique<lcm::LCM>(layout.drone_url(d.id)));
      watches_.push_back(std::make_unique<Watch>());
      for (const LiveModule& m : live_stack(scenario, d.id, layout)) {
        watches_.back()->waiting.insert(channels::status_channel(m.name));
      }
      buses_.back()->subscribe(std::string(channels::kStatusPrefix) + ".*", &Watch::on_status,
                               watches_.back().get());
    }
  }

  // Returns once all are ready; throws std::runtime_error naming those that are not within
  // TIMEOUT (a module that cannot start, crash-looping under its deputy).
  void wait(std::chrono::seconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      std::string missing;
      for (std::size_t i = 0; i < buses_.size(); ++i) {
        while (buses_[i]->handleTimeout(0) > 0) {
        }
        for (const std::string& channel : watches_[i]->waiting) {
          missing += (missing.empty() ? "" : ", ") +
                     ("drone " + std::to_string(scenario_.drones[i].id) + " " + channel);
        }
      }
      if (missing.empty()) return;
      if (std::chrono::steady_clock::now() >= until) {
        throw std::runtime_error("live: modules not ready after " + std::to_string(timeout.count()) +
                                 " s: " + missing);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }

 private:
  struct Watch {
    std::set<std::string> waiting;  // status channels not heard yet
    void on_status(const lcm::ReceiveBuffer*, const std::string& channel) { waiting.erase(channel); }
  };
  const Scenario& scenario_;
  std::vector<std::unique_ptr<lcm::LCM>> buses_;
  std::vector<std::unique_ptr<Watch>> watches_;
};

}  // namespace

nlohmann::json run_live(const Scenario& scenario, RunOptions options) {
  const fs::path bin_dir = fs::read_symlink("/proc/self/exe").parent_path();
  const fs::path run_dir = fs::path("logs/runs") / (scenario.name + "-" + timestamp());
  fs::create_directories(run_dir);
  const BusLayout& layout = options.layout;
  check_multicast_route(layout.world_url());

  std::vector<pid_t> deputies, loggers;
  auto stop_all = [&] {
    for (const DroneSpec& d : scenario.drones) order_exit(layout.drone_url(d.id));
    for (pid_t pid : deputies) stop(pid, SIGTERM);
    for (pid_t pid : loggers) stop(pid, SIGINT);
  };
  try {
    Readiness readiness(scenario, layout);
    loggers.push_back(spawn({"lcm-logger", "--lcm-url=" + layout.world_url(), "-f",
                             (run_dir / "world.lcmlog").string()}));
    for (const DroneSpec& d : scenario.drones) {
      const std::string url = layout.drone_url(d.id);
      const std::string name = "drone" + std::to_string(d.id);
      const fs::path config = run_dir / (name + ".procman.yaml");
      write_deputy_config(config, scenario, d.id, url, bin_dir, layout);
      deputies.push_back(spawn({(bin_dir / "mpcde-deputy").string(), "--config", config.string(),
                                "--lcm-url", url, "--log-dir", (run_dir / name).string()}));
      loggers.push_back(
          spawn({"lcm-logger", "--lcm-url=" + url, "-f", (run_dir / (name + ".lcmlog")).string()}));
      // The streams' own ports, only where the run keeps the stream.
      for (const channels::ChannelSpec* stream : channels::streams()) {
        if (!scenario.logs(stream->name)) continue;
        loggers.push_back(spawn({"lcm-logger", "--lcm-url=" + stream_url(url, stream->port_offset), "-f",
                                 (run_dir / (name + "." + stream->name + ".lcmlog")).string()}));
      }
    }
    spdlog::info("live: {} deputies up, logs in {}; inspect with tools/lcm-spy --drone N",
                 deputies.size(), run_dir.string());
    readiness.wait(std::chrono::seconds(20));
    nlohmann::json result = Simulator(scenario, options).run();
    stop_all();
    result["live_log_dir"] = run_dir.string();
    return result;
  } catch (...) {
    stop_all();
    throw;
  }
}

}  // namespace mpcde::sim
