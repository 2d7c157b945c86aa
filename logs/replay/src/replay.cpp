#include "mpcde/replay/replay.hpp"

#include "mpcde/logs/log_reader.hpp"
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/sim/drone_stack.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <filesystem>
#include <memory>

namespace mpcde::replay {
namespace {

// The module names of a registry column: "traj_optimizer (baselines), sim" -> {traj_optimizer,
// sim}. Commas inside parentheses do not separate.
std::vector<std::string> names_in(const std::string& column) {
  std::vector<std::string> names;
  std::string item;
  int depth = 0;
  auto flush = [&] {
    const auto begin = item.find_first_not_of(' ');
    if (begin != std::string::npos) {
      const auto end = item.find_first_of(" (", begin);
      names.push_back(item.substr(begin, end == std::string::npos ? end : end - begin));
    }
    item.clear();
  };
  for (char c : column) {
    depth += c == '(' ? 1 : c == ')' ? -1 : 0;
    if (c == ',' && depth == 0) {
      flush();
    } else {
      item += c;
    }
  }
  flush();
  return names;
}

bool lists(const std::string& column, const std::string& module) {
  const auto names = names_in(column);
  return std::find(names.begin(), names.end(), module) != names.end();
}

std::string joined(const std::vector<std::string>& items) {
  std::string text;
  for (const auto& i : items) text += (text.empty() ? "" : ", ") + i;
  return text;
}

const sim::StackModule& stack_module(const std::string& pilot, const std::string& module) {
  const std::vector<sim::StackModule>* stack = nullptr;
  try {
    stack = &sim::drone_stack(pilot);
  } catch (const std::invalid_argument&) {
    throw ReplayError("--pilot: unknown pilot '" + pilot + "' (known: " + sim::pilot_names() + ")");
  }
  std::vector<std::string> names;
  for (const sim::StackModule& m : *stack) {
    if (m.name == module) return m;
    names.push_back(m.name);
  }
  throw ReplayError("--module: unknown module '" + module + "' (pilot " + pilot +
                    " has: " + joined(names) + ")");
}

std::unique_ptr<logs::LogReader> open_log(const std::string& path) {
  try {
    return std::make_unique<logs::LogReader>(path);
  } catch (const std::exception& e) {
    throw ReplayError(e.what());
  }
}

void check_distinct(const std::string& input, const std::string& output) {
  std::error_code ec;
  if (std::filesystem::equivalent(input, output, ec)) {
    throw ReplayError(output + ": is the input log too; write the output elsewhere");
  }
}

std::unique_ptr<lcm::LogFile> create_log(const std::string& path) {
  auto log = std::make_unique<lcm::LogFile>(path, "w");
  if (!log->good()) throw ReplayError(path + ": cannot write the output log");
  return log;
}

// Writes every message the module publishes, stamped with module time.
struct Recorder {
  const std::set<std::string>* inputs;
  const Module* module;
  lcm::LogFile* log;
  int64_t written = 0;

  static void on_message(const lcm::ReceiveBuffer* buffer, const std::string& channel,
                         Recorder* self) {
    if (self->inputs->count(channel)) return;  // what the replay fed in
    lcm::LogEvent event;
    event.eventnum = self->written++;
    event.timestamp = self->module->now_utime();
    event.channel = channel;
    event.datalen = int32_t(buffer->data_size);
    event.data = buffer->data;
    self->log->writeEvent(&event);
  }
};

}  // namespace

std::vector<std::string> input_channels(const std::string& module) {
  std::vector<std::string> names;
  for (const channels::ChannelSpec& spec : channels::registry()) {
    if (spec.bus == channels::BusKind::kDrone && lists(spec.subscribers, module)) {
      names.push_back(spec.name);
    }
  }
  return names;
}

std::vector<std::string> output_channels(const std::string& module) {
  std::vector<std::string> names;
  for (const channels::ChannelSpec& spec : channels::registry()) {
    if (spec.bus == channels::BusKind::kDrone && lists(spec.publisher, module)) {
      names.push_back(spec.name);
    }
  }
  const std::string status = channels::status_channel(module);
  if (std::find(names.begin(), names.end(), status) == names.end()) names.push_back(status);
  return names;
}

std::optional<std::string> DroneChannels::bus_channel(const std::string& event_channel) {
  const auto slash = event_channel.find('/');
  if (!prefixed_) prefixed_ = slash != std::string::npos;
  if (!*prefixed_) {
    if (slash != std::string::npos) return std::nullopt;
    return event_channel;
  }
  if (event_channel.size() > 1 && event_channel[0] == 'D' && slash != std::string::npos) {
    try {
      drones_seen_.insert(std::stoi(event_channel.substr(1, slash - 1)));
    } catch (const std::exception&) {
      // Not a drone's channel ("DX/..."): it names no drone.
    }
  }
  return logs::strip_prefix(event_channel, "D" + std::to_string(drone_id_));
}

std::string DroneChannels::as_logged(const std::vector<std::string>& channels) const {
  const std::string prefix =
      prefixed_.value_or(true) ? "D" + std::to_string(drone_id_) + "/" : std::string();
  std::vector<std::string> named;
  for (const auto& c : channels) named.push_back(prefix + c);
  std::string text = joined(named);
  if (!prefixed_) return text + " (the log is empty)";
  if (!*prefixed_) return text + " (a log of one bus, channels without a drone prefix)";
  std::string drones;
  for (int d : drones_seen_) drones += (drones.empty() ? "" : ", ") + std::to_string(d);
  return text + " (drones in the log: " + (drones.empty() ? "none" : drones) + ")";
}

ReplayResult replay_module(const ReplayRequest& request) {
  const sim::StackModule& row = stack_module(request.pilot, request.module);
  const std::vector<std::string> inputs = input_channels(request.module);
  const std::set<std::string> input_set(inputs.begin(), inputs.end());
  // Parameters go through the stack table exactly as a scenario's modules.<name> mapping does.
  const ConfigNode params = ConfigNode::load_string_with_overrides(
      "{}", "modules." + request.module, request.overrides, "--set");

  auto reader = open_log(request.input_path);
  check_distinct(request.input_path, request.output_path);
  Bus bus("memq://");
  std::unique_ptr<Module> module = row.make(ModuleContext{bus, request.drone_id, 0}, &params);
  auto log = create_log(request.output_path);
  Recorder recorder{&input_set, module.get(), log.get()};
  bus.lcm().subscribeFunction(".*", &Recorder::on_message, &recorder);

  ReplayResult result;
  for (const auto& c : inputs) result.inputs_by_channel[c] = 0;
  DroneChannels naming(request.drone_id);
  while (auto event = reader->next()) {
    const auto channel = naming.bus_channel(event->channel);
    if (!channel || !input_set.count(*channel)) continue;
    bus.lcm().publish(*channel, event->data.data(), unsigned(event->data.size()));
    // Everything the input caused is handled and written before the next input goes in.
    bus.drain();
    ++result.inputs;
    ++result.inputs_by_channel[*channel];
  }
  result.damage = reader->problem();
  result.outputs = recorder.written;
  if (result.inputs == 0 && result.damage.empty()) {
    log.reset();
    std::filesystem::remove(request.output_path);  // an empty output would pass for a replay
    throw ReplayError(request.input_path + ": no events on " + naming.as_logged(inputs) +
                      ", the inputs of " + request.module);
  }
  return result;
}

CutResult cut(const CutRequest& request) {
  std::set<std::string> keep;
  for (const std::string& m : request.modules) {
    stack_module(request.pilot, m);
    for (const auto& c : input_channels(m)) keep.insert(c);
    for (const auto& c : output_channels(m)) keep.insert(c);
  }
  if (!(request.until_s > 0)) throw ReplayError("--until: must be a positive number of seconds");
  auto reader = open_log(request.input_path);
  check_distinct(request.input_path, request.output_path);
  auto log = create_log(request.output_path);

  CutResult result;
  DroneChannels naming(request.drone_id);
  std::optional<int64_t> first;
  while (auto event = reader->next()) {
    if (!first) first = event->utime;
    // Logs are in time order: nothing after this is wanted.
    if (double(event->utime - *first) >= request.until_s * 1e6) break;
    const auto channel = naming.bus_channel(event->channel);
    if (!channel || !keep.count(*channel)) continue;
    lcm::LogEvent out;
    out.eventnum = result.events++;
    out.timestamp = event->utime;
    out.channel = event->channel;
    out.datalen = int32_t(event->data.size());
    out.data = event->data.data();
    log->writeEvent(&out);
  }
  result.damage = reader->problem();
  if (result.events == 0 && result.damage.empty()) {
    log.reset();
    std::filesystem::remove(request.output_path);
    throw ReplayError(request.input_path + ": no events on " +
                      naming.as_logged(std::vector<std::string>(keep.begin(), keep.end())) +
                      " in the first " + std::to_string(request.until_s) + " s");
  }
  return result;
}

}  // namespace mpcde::replay
