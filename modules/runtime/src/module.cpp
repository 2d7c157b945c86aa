#include "mpcde/runtime/module.hpp"

#include "mpcde/runtime/channels.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>

namespace mpcde {
namespace {

constexpr int64_t kStatusPeriodUs = 1000000;
// A message further ahead of module time than this is taken for a corrupt stamp, not for news:
// accepted, it would move module time on for good and every input after it would look stale.
constexpr int64_t kMaxTimeLeadUs = 10000000;
// ...unless stamps that far ahead keep coming, in order, for this long of their own time: then
// the module's input really did stop for a while (an upstream process stopped, a log spliced)
// and module time jumps to them.
constexpr int64_t kResyncAfterUs = 1000000;
// Far beyond any clock (epoch microseconds are about 2^50.6), and far enough from INT64_MAX that
// adding a horizon to a message time cannot overflow.
constexpr int64_t kMaxUtime = int64_t(1) << 61;

}  // namespace

Module::Module(std::string name, ModuleContext context)
    : name_(std::move(name)),
      drone_id_(context.drone_id),
      bus_(context.bus),
      compute_latency_us_(context.compute_latency_us) {
  status_.utime = 0;
  status_.drone_id = drone_id_;
  status_.module = name_;
  status_.health = module_status_t::HEALTH_OK;
  status_.messages_received = 0;
  status_.messages_rejected = 0;
  status_.messages_published = 0;
  status_.warnings = 0;
}

Module::~Module() {
  for (lcm::Subscription* s : subscriptions_) bus_.lcm().unsubscribe(s);
}

std::string Module::status_channel() const { return channels::status_channel(name_); }

void Module::on_message(const lcm::ReceiveBuffer* buffer, const std::string& channel,
                        Route* route) {
  Module* self = route->module;
  try {
    route->dispatch(buffer->data, int(buffer->data_size));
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
  status_.last_error = channel + ": " + why;
  status_.health = module_status_t::HEALTH_DEGRADED;
  log_problem("rejected " + status_.last_error, status_.messages_rejected);
}

void Module::warn(const std::string& what) {
  ++status_.warnings;
  status_.last_error = what;
  log_problem("warning: " + what, status_.warnings);
}

std::string Module::implausible_time(int64_t utime) {
  if (utime < 0 || utime > kMaxUtime) return "utime " + std::to_string(utime) + " out of range";
  if (status_.messages_received == 0 || utime - now_utime_ <= kMaxTimeLeadUs) {
    ahead_first_utime_ = ahead_last_utime_ = -1;
    return "";
  }
  const bool continues_run = ahead_last_utime_ >= 0 && utime >= ahead_last_utime_ &&
                             utime - ahead_last_utime_ <= kMaxTimeLeadUs;
  if (!continues_run) ahead_first_utime_ = utime;
  ahead_last_utime_ = utime;
  if (utime - ahead_first_utime_ >= kResyncAfterUs) {
    warn("input resumed " + std::to_string((utime - now_utime_) / 1000000) +
         " s ahead of module time: module time jumps to it");
    ahead_first_utime_ = ahead_last_utime_ = -1;
    return "";
  }
  return "utime " + std::to_string(utime) + " is " +
         std::to_string((utime - now_utime_) / 1000000) + " s ahead of module time";
}

void Module::accept(int64_t utime) {
  ++status_.messages_received;
  now_utime_ = std::max(now_utime_, utime);
  if (last_status_utime_ < 0 || now_utime_ - last_status_utime_ >= kStatusPeriodUs) {
    publish_status();
  }
}

void Module::publish_status() {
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
