// The byte links MAVLink travels on: UDP, a serial device, and an in-memory pair (the simulator's
// batch mode, where a hosted bridge and the test vehicle share a thread and must stay
// deterministic). Each moves whole frames' bytes and never blocks.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mpcde::mavlink {

class Link {
 public:
  virtual ~Link() = default;
  // Sends BYTES (whole frames); false when the link could not (no peer yet, a write error).
  virtual bool send(const std::vector<uint8_t>& bytes) = 0;
  // The bytes that arrived since the last call, without waiting (empty: none).
  virtual std::vector<uint8_t> receive() = 0;
  // A descriptor to poll() for arrivals; -1 for the in-memory link.
  virtual int fd() const { return -1; }
  virtual std::string describe() const = 0;
  int64_t send_failures() const { return send_failures_; }

 protected:
  int64_t send_failures_ = 0;
};

// Opens URL:
//   udp://HOST:PORT   sends to HOST:PORT, from a port of its own, and hears what comes back
//   udp://:PORT       listens on PORT and answers whoever spoke last (how PX4 SITL's offboard link
//                     reaches a companion computer: it sends to 14540)
//   serial:DEVICE[:BAUD], or a path under /dev/ with an optional :BAUD (default 921600), raw 8N1
// Throws std::invalid_argument (a malformed URL) or std::runtime_error (cannot open), with why.
std::unique_ptr<Link> open_link(const std::string& url);

// Two ends of an in-memory link: what one sends, the other receives.
std::pair<std::unique_ptr<Link>, std::unique_ptr<Link>> memory_link_pair();

}  // namespace mpcde::mavlink
