#include "mpcde/runtime/lcm_wire.hpp"

#include <algorithm>
#include <cstring>

namespace mpcde::lcm_wire {
namespace {

// Unfinished messages may hold this much in all (a few images of every stream).
constexpr std::size_t kMaxHeldBytes = 256u << 20;

uint32_t be32(const uint8_t* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}
uint16_t be16(const uint8_t* p) { return uint16_t(p[0] << 8 | p[1]); }

// The length of the NUL-terminated channel name at P within SIZE bytes; -1 when it has no NUL
// there, is empty or is longer than LCM allows.
long channel_length(const uint8_t* p, std::size_t size) {
  const void* nul = std::memchr(p, 0, std::min(size, kMaxChannel + 1));
  if (!nul) return -1;
  const long length = static_cast<const uint8_t*>(nul) - p;
  return length == 0 ? -1 : length;
}

}  // namespace

bool Reassembler::refuse(const char* why) {
  ++malformed_;
  last_problem_ = why;
  return false;
}

bool Reassembler::add(const uint8_t* datagram, std::size_t size, uint64_t sender, MessageView* out) {
  if (size < kShortHeader) return refuse("datagram shorter than an LCM header");
  const uint32_t magic = be32(datagram);
  if (magic == kShortMagic) {
    const long length = channel_length(datagram + kShortHeader, size - kShortHeader);
    if (length < 0) return refuse("short message without a channel name of 1-63 characters");
    out->channel.assign(reinterpret_cast<const char*>(datagram + kShortHeader), std::size_t(length));
    out->data = datagram + kShortHeader + length + 1;
    out->size = size - kShortHeader - std::size_t(length) - 1;
    return true;
  }
  if (magic != kFragmentMagic) return refuse("not an LCM datagram (magic)");
  if (size < kFragmentHeader) return refuse("fragment shorter than its header");
  const uint32_t sequence = be32(datagram + 4), total = be32(datagram + 8);
  const uint32_t offset = be32(datagram + 12);
  const uint16_t number = be16(datagram + 16), count = be16(datagram + 18);
  if (total > kMaxMessage) return refuse("fragmented message larger than 64 MB");
  if (count == 0 || number >= count) return refuse("fragment number not below the count");

  auto found = partial_.find(sender);
  if (found != partial_.end() &&
      (found->second.sequence != sequence || found->second.data.size() != total ||
       found->second.seen.size() != count)) {
    held_bytes_ -= found->second.data.size();
    partial_.erase(found);
    found = partial_.end();
    ++abandoned_;
  }
  const uint8_t* data = datagram + kFragmentHeader;
  std::size_t length = size - kFragmentHeader;
  std::string channel;
  if (number == 0) {
    const long name = channel_length(data, length);
    if (name < 0) return refuse("first fragment without a channel name of 1-63 characters");
    channel.assign(reinterpret_cast<const char*>(data), std::size_t(name));
    data += name + 1;
    length -= std::size_t(name) + 1;
  }
  if (uint64_t(offset) + length > total) return refuse("fragment beyond its message's size");
  if (found == partial_.end()) {
    if (held_bytes_ + total > kMaxHeldBytes) {
      abandoned_ += int64_t(partial_.size());
      partial_.clear();
      held_bytes_ = 0;
    }
    Partial fresh;
    fresh.sequence = sequence;
    fresh.data.assign(total, 0);
    fresh.seen.assign(count, false);
    fresh.missing = count;
    held_bytes_ += total;
    found = partial_.emplace(sender, std::move(fresh)).first;
  }
  Partial& partial = found->second;
  if (partial.seen[number]) return false;  // a duplicate: already in
  partial.seen[number] = true;
  --partial.missing;
  if (number == 0) partial.channel = std::move(channel);
  if (length > 0) std::memcpy(partial.data.data() + offset, data, length);
  if (partial.missing > 0) return false;
  complete_ = std::move(partial.data);
  out->channel = std::move(partial.channel);
  out->data = complete_.data();
  out->size = complete_.size();
  held_bytes_ -= total;
  partial_.erase(found);
  return true;
}

}  // namespace mpcde::lcm_wire
