// Per-drone LCM buses. Drone i's bus is its own multicast port on the host (ttl=0); the world
// bus (simulator truth) has port base+0. A module learns its bus only from here. The streams
// of a drone bus (images, the local map) travel on ports of their own
// (channels::ChannelSpec::port_offset).
#pragma once

#include "mpcde/runtime/lcm_wire.hpp"

#include <lcm/lcm-cpp.hpp>
#include <poll.h>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <vector>
#include <stdexcept>
#include <string>

namespace mpcde {

class BusError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BusLayout {
  std::string group = "239.255.76.67";  // multicast group shared by every bus
  int base_port = 7670;                 // world bus port; drone i uses base_port + i

  std::string drone_url(int drone_id) const;
  std::string world_url() const;
  // The UDP port on 127.0.0.1 where the simulator's MAVLink test vehicle of a drone flown through
  // mpcde-px4-bridge listens in live mode: base_port + 1000 + id.
  int mavlink_port(int drone_id) const { return base_port + 1000 + drone_id; }
};

// "1-6", "2,4", "1-3,7": drone ids in [1, 250], in the order given, each once (for the tools
// that speak to several drones' buses). Throws BusError saying what is wrong.
std::vector<int> parse_drone_list(const std::string& text);

// The bus a module process uses: --lcm-url if given, else $LCM_DEFAULT_URL (set by procman).
// Throws BusError if neither is set: no module falls back to a built-in address.
std::string resolve_bus_url(const std::optional<std::string>& cli_url);

// For udpm URLs: throws BusError, with the commands that fix it, unless multicast to the URL's
// group leaves through the loopback interface. Other providers (memq, file) pass.
void check_multicast_route(const std::string& url);

// The URL of the port PORT_OFFSET above udpm URL's, options kept, with a kernel receive buffer
// for several images (4 MB, or net.core.rmem_max if less) unless URL names one; other providers
// (memq, file) carry every channel on one instance: URL itself. Throws BusError past port 65535.
std::string stream_url(const std::string& url, int port_offset);

// One bus, with a drain for deterministic stepping. On udpm, each stream has an LCM instance on
// its own port, opened when the stream is first published or listened to, so that a process
// that does neither is not sent it.
class Bus {
 public:
  // How a udpm bus is read. kLcm: by its LCM instances, whatever subscribed to them (lcm() or
  // subscribe()); LCM's receive thread wakes for every datagram on a port and hands each
  // subscribed message to the handling thread, another wake-up. kDirect: subscribe()'s channels
  // by the bus's own sockets, which take whatever has arrived at one wake-up (the module
  // processes; lcm() is then for publishing only). Other providers are always read by LCM.
  enum class Reading { kLcm, kDirect };
  explicit Bus(const std::string& url, Reading reading = Reading::kLcm);
  ~Bus();
  Bus(const Bus&) = delete;
  Bus& operator=(const Bus&) = delete;

  // A message's channel and encoded bytes, valid for the call.
  using Handler = std::function<void(const std::string& channel, const void* data, int size)>;
  // Calls HANDLER with every message on CHANNEL (an exact name) wherever the channel is heard
  // (listeners_of); returns what unsubscribe() takes. Not from inside a handler.
  int subscribe(const std::string& channel, Handler handler);
  void unsubscribe(int subscription);
  // Direct reading: datagrams refused as not LCM's (each logged, the first ten and then every
  // hundredth; a Module's status counts them as rejections).
  int64_t malformed_datagrams() const;
  // Why the last malformed datagram was refused ("" before one).
  const std::string& last_refusal() const { return last_refusal_; }

  // The instance on the bus's own port.
  lcm::LCM& lcm() { return *lcm_; }
  const std::string& url() const { return url_; }

  // Where CHANNEL is published: its stream's port, else the bus's.
  lcm::LCM& publisher_of(const std::string& channel);
  // Where CHANNEL is heard: the bus's port and, for a stream, its own (a recorded log played
  // back onto the bus, or a camera driver that knows one port, sends images there).
  std::vector<lcm::LCM*> listeners_of(const std::string& channel);

  // Handles every message already queued (memq, or received sockets) without waiting; returns
  // how many were handled. Messages published by handlers are handled in the same call.
  int drain();
  // Waits up to TIMEOUT_MS for a message on any of the bus's ports and handles it (read
  // directly: every message that has arrived); returns false on timeout.
  bool handle_one(int timeout_ms);

  // Modelled compute latency in batch mode: the message is published once release_due() reaches
  // RELEASE_UTIME; messages due at the same time keep their order.
  void publish_deferred(const std::string& channel, std::vector<uint8_t> bytes,
                        int64_t release_utime);
  // Publishes every deferred message due at or before UTIME; returns how many.
  int release_due(int64_t utime);
  bool has_deferred() const { return !deferred_.empty(); }
  // Whether release_due(UTIME) would publish any.
  bool has_due(int64_t utime) const { return !deferred_.empty() && deferred_.begin()->first.first <= utime; }

 private:
  // The stream instance for CHANNEL's port, opened now if need be; nullptr when CHANNEL has no
  // port of its own here.
  lcm::LCM* stream_of(const std::string& channel);
  // Direct reading.
  struct Receiver;
  struct Subscriber {
    std::string channel;
    Handler handler;
  };
  // Opens the direct reading of the port PORT_OFFSET above the bus's, if not yet open.
  void listen_directly(int port_offset);
  // Reads what has arrived on R and hands out the messages; returns how many datagrams came.
  int read_datagrams(Receiver& r, int* handled);

  std::string url_;
  std::unique_ptr<lcm::LCM> lcm_;
  std::map<int, std::unique_ptr<lcm::LCM>> streams_;  // by port offset
  // The instances handled: the bus's and the streams listened to. Handling a stream (or asking
  // for its file descriptor) makes LCM join its port, and a mere publisher would then be sent
  // its own images.
  std::vector<lcm::LCM*> listened_;
  bool has_streams_;  // udpm: the streams have ports of their own; else all share lcm_
  bool direct_;       // udpm read by the bus's own sockets
  std::size_t last_handled_ = 0;  // in listened_, by handle_one
  std::map<int, Subscriber> subscribers_;  // by subscription
  std::map<int, std::vector<std::pair<lcm::LCM*, lcm::Subscription*>>> lcm_subscriptions_;
  int next_subscription_ = 0;
  std::vector<std::unique_ptr<Receiver>> receivers_;  // direct reading: one per port
  std::vector<pollfd> receiver_fds_;                  // theirs, in order, for handle_one
  std::vector<uint8_t> datagrams_;                    // their reading batch
  std::string last_refusal_;
  // (release time, sequence) -> (channel, bytes)
  std::map<std::pair<int64_t, uint64_t>, std::pair<std::string, std::vector<uint8_t>>> deferred_;
  uint64_t deferred_sequence_ = 0;
};

}  // namespace mpcde
