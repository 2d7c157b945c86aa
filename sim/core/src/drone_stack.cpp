#include "mpcde/sim/drone_stack.hpp"

#include "mpcde/runtime/messages.hpp"
#include "scripted_pilot.hpp"

#include <stdexcept>

namespace mpcde::sim {

namespace {

const std::map<std::string, std::vector<StackModule>>& stacks() {
  static const std::map<std::string, std::vector<StackModule>> table = {
      {"scripted",
       {{"scripted_pilot", "mpcde-scripted-pilot",
         [](ModuleContext c) {
           return std::make_unique<scripted_pilot::ScriptedPilot>(c, scripted_pilot::Params{});
         }}}},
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

std::vector<std::unique_ptr<Module>> host_drone_stack(const std::string& pilot, Bus& bus,
                                                      int drone_id,
                                                      const std::map<std::string, double>& latency_s) {
  std::vector<std::unique_ptr<Module>> modules;
  for (const StackModule& m : drone_stack(pilot)) {
    const auto latency = latency_s.find(m.name);
    const int64_t latency_us = latency == latency_s.end() ? 0 : seconds_to_utime(latency->second);
    modules.push_back(m.make(ModuleContext{bus, drone_id, latency_us}));
  }
  return modules;
}

}  // namespace mpcde::sim
