// mpcde-deputy --config FILE [--lcm-url URL] [--log-dir DIR]: runs and supervises the commands of
// FILE, reports them on PROCMAN_STATUS and obeys PROCMAN_ORDER. Exits 0 after an EXIT order or
// SIGINT/SIGTERM, 2 on a bad command line, config, bus or log folder (before starting anything).
#include "deputy.hpp"

#include "mpcde/procman/deputy_config.hpp"
#include "mpcde/runtime/bus.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <optional>

int main(int argc, char** argv) {
  using namespace mpcde;
  CLI::App app{"procman deputy: runs, watches and respawns the commands of a YAML config", "mpcde-deputy"};
  std::string config_path, url, log_dir;
  app.add_option("--config", config_path, "deputy YAML config")->required();
  app.add_option("--lcm-url", url, "bus URL (default: $LCM_DEFAULT_URL)");
  app.add_option("--log-dir", log_dir, "folder of the command logs (overrides the config's log_dir)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    procman::UniqueFd signals = procman::block_signals_into_fd();  // first: see its comment
    const procman::DeputyConfig config = procman::load_deputy_config(config_path);
    const std::string bus_url = resolve_bus_url(url.empty() ? std::nullopt : std::optional(url));
    check_multicast_route(bus_url);
    Bus bus(bus_url);
    procman::Deputy deputy(config, log_dir.empty() ? config.log_dir.value_or(config.default_log_dir()) : log_dir,
                           bus, std::move(signals));
    return deputy.run();
  } catch (const std::exception& e) {
    std::cerr << "mpcde-deputy: " << e.what() << "\n";
    return 2;
  }
}
