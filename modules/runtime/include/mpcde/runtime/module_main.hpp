// The process shell of a module: `NAME --drone N [--lcm-url URL] [--params FILE] [--set K=V]`.
// M must offer `using Params = ...` (with `void declare(ParamSet&)`) and M(ModuleContext, Params).
#pragma once

#include "mpcde/cpu_build/baseline_libm.hpp"
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/memory.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <csignal>
#include <iostream>
#include <optional>

namespace mpcde {

namespace detail {
inline volatile std::sig_atomic_t stop_requested = 0;
inline void request_stop(int) { stop_requested = 1; }
// Polls of 100 ms without traffic after which the status is published anyway.
constexpr int kIdlePollsPerStatus = 10;
}  // namespace detail

template <class M>
int module_main(int argc, char** argv, const std::string& name, const std::string& description) {
  cpu_build::use_baseline_libm(argv);
  reuse_freed_memory();
  CLI::App app{description, name};
  int drone_id = 0;
  std::string url;
  std::string params_file;
  std::vector<std::string> overrides;
  bool print_params = false;
  app.add_option("--drone", drone_id, "this drone's id")->check(CLI::Range(1, 250));
  app.add_option("--lcm-url", url, "bus URL (default: $LCM_DEFAULT_URL)");
  app.add_option("--params", params_file, "YAML parameter file");
  app.add_option("--set", overrides, "KEY=VALUE parameter override (repeatable)");
  app.add_flag("--print-params", print_params, "print the parameter table (Markdown) and exit");
  CLI11_PARSE(app, argc, argv);

  typename M::Params params;
  ParamSet declared(name);
  params.declare(declared);
  if (print_params) {
    std::cout << declared.markdown();
    return 0;
  }
  try {
    if (drone_id == 0) throw ConfigError(name + ": --drone is required");
    if (!params_file.empty()) declared.load_file(params_file);
    for (const auto& o : overrides) declared.apply_override(o, "--set");
    const std::string bus_url = resolve_bus_url(url.empty() ? std::nullopt : std::optional(url));
    check_multicast_route(bus_url);
    Bus bus(bus_url, Bus::Reading::kDirect);
    std::optional<M> module;
    module.emplace(ModuleContext{bus, drone_id}, params);
    std::signal(SIGINT, detail::request_stop);
    std::signal(SIGTERM, detail::request_stop);
    spdlog::info("[drone {} {}] running on {}", drone_id, name, bus_url);
    module->publish_status();  // subscribed and ready: what the live launcher waits for
    int idle_polls = 0;
    while (!detail::stop_requested) {
      if (bus.handle_one(100)) {
        idle_polls = 0;
      } else if (++idle_polls >= detail::kIdlePollsPerStatus) {
        module->publish_status();
        idle_polls = 0;
      }
      if (module->clock_reset_requested()) {
        // Its state belongs to the old clock: a fresh module, as if the process had restarted.
        spdlog::warn("[drone {} {}] the inputs' clock was reset: the module starts afresh",
                     drone_id, name);
        module.reset();
        module.emplace(ModuleContext{bus, drone_id}, params);
      }
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  }
}

}  // namespace mpcde
