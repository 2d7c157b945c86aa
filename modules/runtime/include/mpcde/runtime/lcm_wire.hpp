// LCM's UDP multicast wire format, read: the datagrams of LCM 1.3's udpm provider turned back
// into messages, without I/O. A message that fits one datagram is sent whole ("LC02": magic,
// sequence number, the channel's NUL-terminated name, the payload); a longer one in fragments
// ("LC03": magic, sequence number, payload size, this fragment's offset in the payload, its
// number and the message's count of fragments, all big-endian; the first fragment carries the
// channel's name before its data). The Bus reads its sockets with this where LCM's receive thread
// would cost a wake-up per datagram (bus.hpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace mpcde::lcm_wire {

constexpr uint32_t kShortMagic = 0x4c433032;     // "LC02"
constexpr uint32_t kFragmentMagic = 0x4c433033;  // "LC03"
constexpr std::size_t kShortHeader = 8;          // magic, sequence number
constexpr std::size_t kFragmentHeader = 20;      // and size, offset, number, count
constexpr std::size_t kMaxChannel = 63;          // LCM_MAX_CHANNEL_NAME_LENGTH
constexpr uint32_t kMaxMessage = 64u << 20;      // bytes: larger claims are refused, not allocated

// A message read from the datagrams; DATA stays valid until the reader's next add().
struct MessageView {
  std::string channel;
  const uint8_t* data = nullptr;
  std::size_t size = 0;
};

class Reassembler {
 public:
  // Reads one datagram from SENDER (any key that tells senders apart: address and port). True
  // when it completes a message, then in *OUT. A malformed datagram is counted and dropped,
  // and so is a sender's unfinished message when the sender starts another.
  bool add(const uint8_t* datagram, std::size_t size, uint64_t sender, MessageView* out);

  int64_t malformed() const { return malformed_; }
  // Messages left unfinished: a fragment lost, or a new message from the same sender first.
  int64_t abandoned() const { return abandoned_; }
  // Why the last malformed datagram was refused.
  const std::string& last_problem() const { return last_problem_; }

 private:
  struct Partial {
    uint32_t sequence = 0;
    std::string channel;  // from fragment 0
    std::vector<uint8_t> data;
    std::vector<bool> seen;  // per fragment
    uint32_t missing = 0;
  };
  bool refuse(const char* why);

  // Senders' unfinished messages; held bytes are capped, past the cap all are dropped.
  std::unordered_map<uint64_t, Partial> partial_;
  std::size_t held_bytes_ = 0;
  std::vector<uint8_t> complete_;  // the last message completed from fragments
  int64_t malformed_ = 0;
  int64_t abandoned_ = 0;
  std::string last_problem_;
};

}  // namespace mpcde::lcm_wire
