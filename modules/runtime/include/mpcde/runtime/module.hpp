// The module runtime. A module is a class whose handlers take decoded messages and publish
// messages; its only clock is the utime of the messages it has accepted. The same class runs as
// its own process (module_main.hpp) or hosted beside its drone's other modules on a memq bus.
#pragma once

#include "mpcde/module_status_t.hpp"
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/decoding.hpp"

#include <algorithm>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mpcde {

// Thrown by a handler for input it cannot use (a NaN, a wrong size, time going backwards): the
// runtime counts it, reports it in the module status and drops the message.
class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// How often each module reported each kind of problem (a warning's text up to its first colon,
// "rejected CHANNEL"), every one counted, not only those the log shows: the summary of a run.
// Safe to add to from several threads (the simulator steps its drones' modules in parallel).
class ProblemTally {
 public:
  using Key = std::pair<std::string, std::string>;  // module, kind
  void add(const std::string& module, const std::string& kind) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++counts_[{module, kind}];
  }
  std::map<Key, int64_t> counts() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return counts_;
  }

 private:
  mutable std::mutex mutex_;
  std::map<Key, int64_t> counts_;
};

struct ModuleContext {
  Bus& bus;
  int drone_id;
  // Batch mode stands for onboard computation by delaying every output this long after the
  // module time of the input that caused it. Process mode: 0 (the computation is real).
  int64_t compute_latency_us = 0;
  // Where the host counts the module's problems (the simulator), if anywhere.
  ProblemTally* problems = nullptr;
};

class Module {
 public:
  Module(std::string name, ModuleContext context);
  virtual ~Module();
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  const std::string& name() const { return name_; }
  int drone_id() const { return drone_id_; }
  // Module time: the newest utime among accepted inputs (0 before the first).
  int64_t now_utime() const { return now_utime_; }
  const module_status_t& status() const { return status_; }
  std::string status_channel() const;
  // The channels it subscribes to, in the order it subscribed (what a harness may feed it).
  std::vector<std::string> input_channels() const;
  // Publishes the status now (the runtime also does so every second of module time).
  void publish_status();
  // The inputs' clock went back for good (a restarted source): the module's per-stream state
  // refuses them, so its process makes it afresh (module_main). Until then input is rejected.
  bool clock_reset_requested() const { return clock_reset_requested_; }

 protected:
  // Decodes every message on CHANNEL as Msg and calls (this->*handler)(msg).
  template <class Msg, class Self>
  void subscribe(const std::string& channel, void (Self::*handler)(const Msg&));
  template <class Msg>
  void publish(const std::string& channel, const Msg& msg);
  // Input accepted after a repair: counted and reported, not dropped.
  void warn(const std::string& what);
  // Input from outside the bus (a vehicle's MAVLink stream): its stamp judged and taken as a
  // subscribed message's is, before the caller handles it; false (counted as rejected on SOURCE)
  // when the stamp cannot be used.
  bool accept_external(const std::string& source, int64_t utime);
  // Input the caller could not use: counted and reported, as a subscribed message's rejection.
  void reject(const std::string& channel, const std::string& why);
  Bus& bus() { return bus_; }

 private:
  struct Route {
    Module* module;
    std::string channel;
    std::function<void(const void* data, int size)> dispatch;
  };
  static void on_message(const void* data, int size, const std::string& channel, Route* route);
  void accept(int64_t utime);
  // Why UTIME cannot be a time this module should run on, "" when it can.
  std::string implausible_time(int64_t utime, const std::string& channel);
  void log_problem(const std::string& what, int64_t count);

  std::string name_;
  int drone_id_;
  Bus& bus_;
  int64_t compute_latency_us_;
  ProblemTally* problems_;
  int64_t now_utime_ = 0;
  int64_t input_utime_ = 0;  // utime of the message being handled
  // The run of stamps off module time rejected last (module.cpp, kMaxStepUs): a new clock once
  // it is long enough.
  struct JumpCandidate {
    int64_t first_utime = 0, last_utime = 0;
    int messages = 0;
    std::set<std::string> channels;  // those its stamps came on
  } jump_;
  bool clock_reset_requested_ = false;
  int64_t clock_utime_ = -1;  // the newest stamp on the clock (-1: none yet)
  int64_t last_status_utime_ = -1;
  int64_t rejected_at_last_status_ = 0;
  int64_t bus_refusals_counted_;  // the bus's malformed datagrams already in the status
  module_status_t status_;
  std::vector<std::unique_ptr<Route>> routes_;
  std::vector<int> subscriptions_;  // the bus's
};

template <class Msg, class Self>
void Module::subscribe(const std::string& channel, void (Self::*handler)(const Msg&)) {
  Self* self = static_cast<Self*>(this);
  auto route = std::make_unique<Route>();
  route->module = this;
  route->channel = channel;
  route->dispatch = [this, self, handler, channel](const void* data, int size) {
    std::optional<Msg> decoded = decode_message<Msg>(data, size);
    if (!decoded) {
      reject(channel, "undecodable " + std::string(Msg::getTypeName()) + " (" +
                          std::to_string(size) + " bytes)");
      return;
    }
    const Msg& msg = *decoded;
    if (const std::string why = implausible_time(msg.utime, channel); !why.empty()) {
      reject(channel, why);
      return;
    }
    input_utime_ = msg.utime;
    (self->*handler)(msg);
    accept(msg.utime);
  };
  subscriptions_.push_back(bus_.subscribe(channel, [r = route.get()](const std::string& on, const void* data, int size) {
    on_message(data, size, on, r);
  }));
  routes_.push_back(std::move(route));
}

template <class Msg>
void Module::publish(const std::string& channel, const Msg& msg) {
  ++status_.messages_published;
  if (compute_latency_us_ <= 0) {
    bus_.publisher_of(channel).publish(channel, &msg);
    return;
  }
  std::vector<uint8_t> bytes = encode_message(msg);
  // The output answers the input being handled, whose time may be newer than module time.
  bus_.publish_deferred(channel, std::move(bytes),
                        std::max(now_utime_, input_utime_) + compute_latency_us_);
}

}  // namespace mpcde
