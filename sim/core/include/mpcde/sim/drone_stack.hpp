// The modules that fly one drone, in one table: hosted in the simulator's process in batch mode,
// or started as processes (one per module) under procman in live mode. New modules are added
// here, so that `mpcde run` always flies the most complete pipeline there is.
#pragma once

#include "mpcde/px4_bridge/px4_bridge_module.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/module.hpp"

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mpcde::sim {

struct StackModule {
  std::string name;        // module name (the key of the scenario's latency_s and modules)
  std::string executable;  // process of the module, in the build's bin folder
  // Builds the module with its defaults overridden by PARAMS (a mapping of its parameters, or
  // nullptr); an unknown or bad parameter is a ConfigError.
  std::function<std::unique_ptr<Module>(ModuleContext, const ConfigNode* params)> make;
  // Only checks PARAMS, building nothing.
  std::function<void(const ConfigNode& params)> check;
  // The values the module runs with, its defaults overridden by PARAMS, as YAML (ParamSet::yaml).
  std::function<std::string(const ConfigNode* params, int indent)> describe;
};

// The modules of the pilot named PILOT, in start order; throws std::invalid_argument if unknown.
const std::vector<StackModule>& drone_stack(const std::string& pilot);


// The known pilots, comma-separated, for error messages.
std::string pilot_names();

// Module parameters as the scenario gives them: module name -> YAML mapping text.
using ModuleParams = std::map<std::string, std::string>;

// Every module of PILOT's stack with the values it runs with (defaults, then PARAMS), as one
// YAML mapping: module name, then its parameters.
std::string stack_params_yaml(const std::string& pilot, const ModuleParams& params);

// The PX4 bridge of a drone flown through the MAVLink test vehicle (bridge: mavlink) stands beside
// the pilot's stack (it needs the vehicle's link): its parameters, the scenario's
// modules.px4_bridge over its defaults, as values and as YAML; a bad one is a ConfigError.
inline constexpr const char* kPx4BridgeModule = "px4_bridge";
inline constexpr const char* kPx4BridgeExecutable = "mpcde-px4-bridge";
px4_bridge::Params px4_bridge_params(const ConfigNode* params, std::string* yaml = nullptr, int indent = 0);
px4_bridge::Params px4_bridge_params(const ModuleParams& params, std::string* yaml = nullptr, int indent = 0);

// Builds module M of a pilot on BUS with its modelled compute latency and parameters; its
// problems are counted in PROBLEMS, if given.
std::unique_ptr<Module> host_stack_module(const StackModule& m, Bus& bus, int drone_id,
                                          const std::map<std::string, double>& latency_s,
                                          const ModuleParams& params, ProblemTally* problems = nullptr);

// Builds every module of PILOT on BUS, in the order of drone_stack(PILOT).
std::vector<std::unique_ptr<Module>> host_drone_stack(const std::string& pilot, Bus& bus,
                                                      int drone_id,
                                                      const std::map<std::string, double>& latency_s,
                                                      const ModuleParams& params,
                                                      ProblemTally* problems = nullptr);

}  // namespace mpcde::sim
