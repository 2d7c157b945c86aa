#include "mpcde/runtime/module.hpp"

#include "mpcde/cpu_build/cpu_build.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/messages.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace mpcde {
namespace {

constexpr int64_t kStatusPeriodUs = 1000000;
// Module time follows the stamps of its inputs, judged against the clock: the newest stamp that
// was on it. A stamp up to kMaxLagUs ahead of the clock or behind it is on it: passed to the
// handler (module time moves to it if later and the handler accepts the message; a message
// refused for its content still moves the clock, its stamp was plausible). So is one up to
// kMaxLeadUs ahead for a module of one input, whose clock stops when its input pauses (a tracker
// whose detector skips frames without depth). For a module of several inputs such a lead is
// taken once a second channel leads with it (all its inputs paused: a sensor dropout) or
// kConfirmMessages of it span kConfirmSpanUs on one: the other inputs keep its clock going, and a
// single stamp that leads them all is a corrupt one (fault suite, corrupt5: one moved every
// odometry consumer's clock, and the true stamps after it looked like a clock reset). A stamp
// further off is a corrupt one or a new clock. Taken as a corrupt one,
// it is rejected, and no single stamp moves module time far (accepted, a stamp 10 s ahead made
// every input after it look stale for 10 s). Taken as a new clock when kConfirmMessages such
// stamps come in a row, no stamp on the clock between them, each within kMaxLagUs of the one
// before, spanning at least kConfirmSpanUs of their own time, on two channels or more (on the
// one, if the module has one input): the module's inputs really jumped (every input stopped for
// a while, an upstream process restarted, a log spliced); one source whose clock went wrong
// while the others' did not never qualifies. Ahead, module time jumps to them; behind, the
// module asks to be made afresh (clock_reset_requested()), since the state its handlers keep per
// stream would refuse every later input as going backwards.
constexpr int64_t kMaxLeadUs = 2000000;   // ahead of the clock
constexpr int64_t kMaxLagUs = 500000;     // behind it
constexpr int kConfirmMessages = 5;
constexpr int64_t kConfirmSpanUs = 100000;
// Far beyond any clock (epoch microseconds are about 2^50.6), and far enough from INT64_MAX that
// adding a horizon to a message time cannot overflow.
constexpr int64_t kMaxUtime = int64_t(1) << 61;

// "12.3": seconds with one decimal.
std::string seconds_text(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", s);
  return text;
}

}  // namespace

Module::Module(std::string name, ModuleContext context)
    : name_(std::move(name)),
      drone_id_(context.drone_id),
      bus_(context.bus),
      compute_latency_us_(context.compute_latency_us),
      problems_(context.problems),
      bus_refusals_counted_(context.bus.malformed_datagrams()) {
  status_.utime = 0;
  status_.drone_id = drone_id_;
  status_.module = name_;
  status_.health = module_status_t::HEALTH_OK;
  status_.messages_received = 0;
  status_.messages_rejected = 0;
  status_.messages_published = 0;
  status_.warnings = 0;
  // A bad MPCDE_KERNELS is refused at start, not at the first message that needs a kernel.
  cpu_build::chosen_build();
}

Module::~Module() {
  for (int subscription : subscriptions_) bus_.unsubscribe(subscription);
}

std::string Module::status_channel() const { return channels::status_channel(name_); }

std::vector<std::string> Module::input_channels() const {
  std::vector<std::string> names;
  for (const auto& route : routes_) names.push_back(route->channel);
  return names;
}

void Module::on_message(const void* data, int size, const std::string& channel, Route* route) {
  Module* self = route->module;
  try {
    route->dispatch(data, size);
  } catch (const BadInput& e) {
    self->reject(channel, e.what());
  } catch (const std::exception& e) {
    // Decoding allocates and handlers may throw: whatever it is, the message is dropped and the
    // module lives on.
    self->reject(channel, std::string("error while handling: ") + e.what());
  }
}

void Module::log_problem(const std::string& what, int64_t count) {
  // The first few in full, then every hundredth, so a flood of bad input cannot flood the log.
  if (count <= 10 || count % 100 == 0) {
    spdlog::warn("[drone {} {}] {} (#{})", drone_id_, name_, what, count);
  }
}

void Module::reject(const std::string& channel, const std::string& why) {
  ++status_.messages_rejected;
  if (problems_) problems_->add(name_, "rejected " + channel);
  status_.last_error = channel + ": " + why;
  status_.health = module_status_t::HEALTH_DEGRADED;
  log_problem("rejected " + status_.last_error, status_.messages_rejected);
}

void Module::warn(const std::string& what) {
  ++status_.warnings;
  if (problems_) problems_->add(name_, what.substr(0, what.find(':')));
  status_.last_error = what;
  log_problem("warning: " + what, status_.warnings);
}

std::string Module::implausible_time(int64_t utime, const std::string& channel) {
  if (utime < 0 || utime > kMaxUtime) return "utime " + std::to_string(utime) + " out of range";
  if (clock_reset_requested_) return "the module waits to start afresh after a clock reset";
  const int64_t lead = utime - clock_utime_;
  // A long lead of one of several inputs waits for confirmation (the rule above).
  const bool single_input = routes_.size() <= 1;
  const bool long_lead = lead > kMaxLagUs && lead <= kMaxLeadUs;
  if (clock_utime_ < 0 || (lead >= -kMaxLagUs && (lead <= kMaxLagUs || (long_lead && single_input)))) {
    jump_ = {};
    clock_utime_ = std::max(clock_utime_, utime);
    return "";
  }
  const bool continues = jump_.messages > 0 && std::abs(utime - jump_.last_utime) <= kMaxLagUs;
  if (!continues) jump_ = {utime, utime, 0, {}};
  jump_.first_utime = std::min(jump_.first_utime, utime);
  jump_.last_utime = utime;
  ++jump_.messages;
  jump_.channels.insert(channel);
  const double offset_s = utime_to_seconds(utime - clock_utime_);
  const std::size_t channels_needed = std::min<std::size_t>(2, routes_.size());
  const bool long_run =
      jump_.messages >= kConfirmMessages && std::abs(utime - jump_.first_utime) >= kConfirmSpanUs;
  const bool confirmed = long_lead ? long_run || jump_.channels.size() >= channels_needed
                                   : long_run && jump_.channels.size() >= channels_needed;
  if (confirmed) {
    jump_ = {};
    if (utime > clock_utime_) {
      clock_utime_ = utime;
      warn("input resumed " + seconds_text(offset_s) + " s ahead of module time (" +
           (long_run ? std::to_string(kConfirmMessages) + " stamps or more in a row"
                     : std::string("on two inputs")) +
           "): module time jumps to it");
      return "";
    }
    clock_reset_requested_ = true;
    warn("input " + seconds_text(-offset_s) + " s behind module time (" +
         std::to_string(kConfirmMessages) + " stamps or more in a row): the clock was reset; the "
         "module asks to start afresh");
    return "utime " + std::to_string(utime) + " is on a clock reset behind module time";
  }
  return "utime " + std::to_string(utime) + " is " + seconds_text(std::abs(offset_s)) + " s " +
         (offset_s > 0 ? "ahead of" : "behind") + " module time";
}

bool Module::accept_external(const std::string& source, int64_t utime) {
  if (const std::string why = implausible_time(utime, source); !why.empty()) {
    reject(source, why);
    return false;
  }
  input_utime_ = utime;
  accept(utime);
  return true;
}

void Module::accept(int64_t utime) {
  ++status_.messages_received;
  now_utime_ = std::max(now_utime_, utime);
  if (last_status_utime_ < 0 || now_utime_ - last_status_utime_ >= kStatusPeriodUs) {
    publish_status();
  }
}

void Module::publish_status() {
  // What the bus refused before any channel could be read from it is this module's lost input.
  if (const int64_t refused = bus_.malformed_datagrams(); refused > bus_refusals_counted_) {
    status_.messages_rejected += refused - bus_refusals_counted_;
    bus_refusals_counted_ = refused;
    status_.last_error = "bus: datagram refused: " + bus_.last_refusal();
    status_.health = module_status_t::HEALTH_DEGRADED;
  }
  if (status_.messages_rejected == rejected_at_last_status_) {
    status_.health = module_status_t::HEALTH_OK;
  }
  rejected_at_last_status_ = status_.messages_rejected;
  last_status_utime_ = now_utime_;
  status_.utime = now_utime_;
  ++status_.messages_published;
  bus_.lcm().publish(status_channel(), &status_);
}

}  // namespace mpcde
