// Process replay: one module of the drone stack, hosted alone on a memq bus, fed the recorded
// inputs of one drone in log order, its every output written to a log.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace mpcde::replay {

// Bad input to a replay or a cut: unknown module, unreadable log, nothing to feed.
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The drone-bus channels the channel registry lists MODULE as a subscriber of.
std::vector<std::string> input_channels(const std::string& module);
// The drone-bus channels the registry lists MODULE as the publisher of, and STATUS_<MODULE>.
std::vector<std::string> output_channels(const std::string& module);

// How a log names one drone's channels. The first event decides: a simulator log (run.lcmlog,
// names with a '/') holds drone N's bus as "D<N>/<CHANNEL>"; any other log (mpcde-log extract
// --drone N, lcm-logger on drone N's bus) is one bus, whose channels are used as they are.
class DroneChannels {
 public:
  explicit DroneChannels(int drone_id) : drone_id_(drone_id) {}
  // The drone-bus channel of EVENT_CHANNEL, or nullopt if the event is not on the drone's bus.
  std::optional<std::string> bus_channel(const std::string& event_channel);
  // For messages: CHANNELS as this log names them, and the drones the log holds.
  std::string as_logged(const std::vector<std::string>& channels) const;

 private:
  int drone_id_;
  std::optional<bool> prefixed_;
  std::set<int> drones_seen_;
};

struct ReplayRequest {
  std::string module;                   // a module of PILOT's stack (drone_stack.hpp)
  std::string pilot = "mpcde";
  int drone_id = 0;
  std::vector<std::string> overrides;   // module parameters, "KEY=VALUE" as `--set` takes them
  std::string input_path;
  std::string output_path;
};

struct ReplayResult {
  int64_t inputs = 0;   // events fed to the module
  std::map<std::string, int64_t> inputs_by_channel;  // every input channel, 0 if the log has none
  int64_t outputs = 0;  // messages it published, all written
  std::string damage;   // where the input log stopped making sense, "" if read to its end
};

// Throws ReplayError, or ConfigError for a bad parameter override. A damaged input log is
// replayed up to the damage, which the result reports.
ReplayResult replay_module(const ReplayRequest& request);

struct CutRequest {
  std::vector<std::string> modules;  // keep the inputs and outputs of these
  std::string pilot = "mpcde";
  int drone_id = 0;
  double until_s = 0;                // keep events less than this after the log's first
  std::string input_path;
  std::string output_path;
};

struct CutResult {
  int64_t events = 0;
  std::string damage;
};

// Writes the events of a log that a replay of MODULES on DRONE_ID needs, or that the modules
// published, with their names and timestamps unchanged. Throws ReplayError.
CutResult cut(const CutRequest& request);

}  // namespace mpcde::replay
