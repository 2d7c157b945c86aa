#include "mpcde/sim/drone_stack.hpp"

#include "mpcde/depth_mapper/depth_mapper_module.hpp"
#include "mpcde/detector/detector_module.hpp"
#include "mpcde/flight_bridge/flight_bridge_module.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/runtime/params.hpp"
#include "mpcde/scripted_pilot/scripted_pilot_module.hpp"
#include "mpcde/tracker/tracker_module.hpp"
#include "mpcde/traj_optimizer/traj_optimizer_module.hpp"
#include "mpcde/yaw_planner/yaw_planner_module.hpp"

#include <stdexcept>

namespace mpcde::sim {
namespace {

// M's parameters: its defaults, then PARAMS; YAML, if given, gets them as text.
template <class M>
typename M::Params params_of(const std::string& name, const ConfigNode* params, std::string* yaml = nullptr,
                             int indent = 0) {
  typename M::Params p;
  ParamSet set(name);
  p.declare(set);
  if (params) set.load(*params);
  if (yaml) *yaml = set.yaml(indent);
  return p;
}

template <class M>
StackModule row(const std::string& name, const std::string& executable) {
  return {name, executable,
          [name](ModuleContext c, const ConfigNode* params) -> std::unique_ptr<Module> {
            return std::make_unique<M>(c, params_of<M>(name, params));
          },
          [name](const ConfigNode& params) { params_of<M>(name, &params); },
          [name](const ConfigNode* params, int indent) {
            std::string yaml;
            params_of<M>(name, params, &yaml, indent);
            return yaml;
          }};
}

const std::map<std::string, std::vector<StackModule>>& stacks() {
  static const std::map<std::string, std::vector<StackModule>> table = {
      // Straight lines to the goal, blind: the floor every planner must beat.
      {"scripted", {row<scripted_pilot::ScriptedPilotModule>("scripted_pilot", "mpcde-scripted-pilot")}},
      // The MP-CDE pipeline.
      {"mpcde",
       {row<depth_mapper::DepthMapperModule>("depth_mapper", "mpcde-depth-mapper"),
        row<detector::DetectorModule>("detector", "mpcde-detector"),
        row<tracker::TrackerModule>("tracker", "mpcde-tracker"),
        row<yaw_planner::YawPlannerModule>("yaw_planner", "mpcde-yaw-planner"),
        row<traj_optimizer::TrajOptimizerModule>("traj_optimizer", "mpcde-traj-optimizer"),
        row<flight_bridge::FlightBridgeModule>("flight_bridge", "mpcde-flight-bridge")}},
      // The baselines of Fig. 6: neighbours known only from trajectories the comm model delivers
      // (run with modules.traj_optimizer.neighbour_source=shared and a comm model), so neither
      // detector nor tracker is needed.
      {"sharing",
       {row<depth_mapper::DepthMapperModule>("depth_mapper", "mpcde-depth-mapper"),
        row<yaw_planner::YawPlannerModule>("yaw_planner", "mpcde-yaw-planner"),
        row<traj_optimizer::TrajOptimizerModule>("traj_optimizer", "mpcde-traj-optimizer"),
        row<flight_bridge::FlightBridgeModule>("flight_bridge", "mpcde-flight-bridge")}},
  };
  return table;
}

}  // namespace

const std::vector<StackModule>& drone_stack(const std::string& pilot) {
  const auto it = stacks().find(pilot);
  if (it == stacks().end()) throw std::invalid_argument("unknown pilot '" + pilot + "'");
  return it->second;
}

std::string pilot_names() {
  std::string names;
  for (const auto& [name, modules] : stacks()) names += (names.empty() ? "" : ", ") + name;
  return names;
}

namespace {

// The scenario's parameters of module M, if it gives any.
std::optional<ConfigNode> given_params(const StackModule& m, const ModuleParams& params) {
  const auto given = params.find(m.name);
  if (given == params.end()) return std::nullopt;
  return ConfigNode::load_string(given->second, "modules." + m.name);
}

}  // namespace

px4_bridge::Params px4_bridge_params(const ConfigNode* params, std::string* yaml, int indent) {
  return params_of<px4_bridge::Px4BridgeModule>(kPx4BridgeModule, params, yaml, indent);
}

px4_bridge::Params px4_bridge_params(const ModuleParams& params, std::string* yaml, int indent) {
  const auto given = params.find(kPx4BridgeModule);
  if (given == params.end()) return px4_bridge_params(nullptr, yaml, indent);
  const ConfigNode node = ConfigNode::load_string(given->second, std::string("modules.") + kPx4BridgeModule);
  return px4_bridge_params(&node, yaml, indent);
}

std::unique_ptr<Module> host_stack_module(const StackModule& m, Bus& bus, int drone_id,
                                          const std::map<std::string, double>& latency_s,
                                          const ModuleParams& params, ProblemTally* problems) {
  const auto latency = latency_s.find(m.name);
  const int64_t latency_us = latency == latency_s.end() ? 0 : seconds_to_utime(latency->second);
  const std::optional<ConfigNode> node = given_params(m, params);
  return m.make(ModuleContext{bus, drone_id, latency_us, problems}, node ? &*node : nullptr);
}

std::string stack_params_yaml(const std::string& pilot, const ModuleParams& params) {
  std::string yaml;
  for (const StackModule& m : drone_stack(pilot)) {
    const std::optional<ConfigNode> node = given_params(m, params);
    yaml += m.name + ":\n" + m.describe(node ? &*node : nullptr, 2);
  }
  return yaml;
}

std::vector<std::unique_ptr<Module>> host_drone_stack(const std::string& pilot, Bus& bus,
                                                      int drone_id,
                                                      const std::map<std::string, double>& latency_s,
                                                      const ModuleParams& params,
                                                      ProblemTally* problems) {
  std::vector<std::unique_ptr<Module>> modules;
  for (const StackModule& m : drone_stack(pilot)) {
    modules.push_back(host_stack_module(m, bus, drone_id, latency_s, params, problems));
  }
  return modules;
}

}  // namespace mpcde::sim
