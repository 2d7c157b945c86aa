#include "mpcde/mavlink/protocol.hpp"

#include <algorithm>

namespace mpcde::mavlink {

uint16_t crc_accumulate(uint8_t byte, uint16_t crc) {
  uint8_t tmp = byte ^ uint8_t(crc & 0xFF);
  tmp ^= uint8_t(tmp << 4);
  return uint16_t((crc >> 8) ^ (uint16_t(tmp) << 8) ^ (uint16_t(tmp) << 3) ^ (tmp >> 4));
}

uint16_t crc16(const uint8_t* data, std::size_t size, uint16_t crc) {
  for (std::size_t i = 0; i < size; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

std::vector<uint8_t> frame_bytes(const Frame& frame, uint8_t crc_extra) {
  std::size_t length = std::min<std::size_t>(frame.payload.size(), 255);
  while (length > 1 && frame.payload[length - 1] == 0) --length;
  std::vector<uint8_t> out;
  out.reserve(kHeaderLength + length + kChecksumLength);
  out.push_back(kMagicV2);
  out.push_back(uint8_t(length));
  out.push_back(0);  // incompatibility flags: unsigned
  out.push_back(0);  // compatibility flags
  out.push_back(frame.seq);
  out.push_back(frame.system_id);
  out.push_back(frame.component_id);
  out.push_back(uint8_t(frame.message_id & 0xFF));
  out.push_back(uint8_t((frame.message_id >> 8) & 0xFF));
  out.push_back(uint8_t((frame.message_id >> 16) & 0xFF));
  out.insert(out.end(), frame.payload.begin(), frame.payload.begin() + std::ptrdiff_t(length));
  uint16_t crc = crc16(out.data() + 1, out.size() - 1);
  crc = crc_accumulate(crc_extra, crc);
  out.push_back(uint8_t(crc & 0xFF));
  out.push_back(uint8_t(crc >> 8));
  return out;
}

FrameParser::FrameParser(CrcExtraOf crc_extra_of) : crc_extra_of_(std::move(crc_extra_of)) {}

void FrameParser::feed(const uint8_t* bytes, std::size_t size, std::vector<Frame>& out) {
  buffer_.insert(buffer_.end(), bytes, bytes + size);
  while (step(out)) {
  }
  buffer_.erase(buffer_.begin(), buffer_.begin() + std::ptrdiff_t(start_));
  start_ = 0;
}

void FrameParser::skip(std::size_t bytes) { start_ += std::min(bytes, buffer_.size() - start_); }

void FrameParser::refuse(int64_t& counter, std::size_t bytes, std::string why) {
  ++counter;
  last_problem_ = std::move(why);
  skip(bytes);
}

bool FrameParser::step(std::vector<Frame>& out) {
  const std::size_t available = buffer_.size() - start_;
  if (available == 0) return false;
  const uint8_t* p = buffer_.data() + start_;
  if (p[0] != kMagicV2 && p[0] != kMagicV1) {
    const uint8_t* next = std::find_if(p, p + available, [](uint8_t b) { return b == kMagicV2 || b == kMagicV1; });
    counts_.garbage_bytes += next - p;
    skip(std::size_t(next - p));
    return true;
  }
  if (available < 2) return false;
  if (p[0] == kMagicV1) {
    // magic, len, seq, sysid, compid, msgid, payload, checksum
    const std::size_t total = 6 + std::size_t(p[1]) + kChecksumLength;
    if (available < total) return false;
    refuse(counts_.mavlink1, total, "a MAVLink 1 frame (this link speaks MAVLink 2)");
    return true;
  }
  if (available < kHeaderLength) return false;
  const std::size_t length = p[1];
  const uint8_t incompat = p[2];
  const uint32_t id = uint32_t(p[7]) | (uint32_t(p[8]) << 8) | (uint32_t(p[9]) << 16);
  if (incompat & ~kIncompatSigned) {
    // A frame whose layout this codec cannot know: its length cannot be trusted either.
    counts_.bad_flags++;
    last_problem_ = "unknown incompatibility flags " + std::to_string(incompat);
    skip(1);
    return true;
  }
  const bool is_signed = incompat & kIncompatSigned;
  const std::size_t total = kHeaderLength + length + kChecksumLength + (is_signed ? kSignatureLength : 0);
  if (available < total) return false;
  const std::optional<uint8_t> extra = crc_extra_of_(id);
  if (!extra) {
    refuse(counts_.unknown_message, total, "message id " + std::to_string(id) + " is not decoded here");
    return true;
  }
  uint16_t crc = crc16(p + 1, kHeaderLength - 1 + length);
  crc = crc_accumulate(*extra, crc);
  const uint16_t sent = uint16_t(p[kHeaderLength + length] | (p[kHeaderLength + length + 1] << 8));
  if (crc != sent) {
    // Perhaps no frame began here at all: look for the next start one byte on.
    counts_.bad_checksum++;
    last_problem_ = "bad checksum on message id " + std::to_string(id);
    skip(1);
    return true;
  }
  if (is_signed) {
    refuse(counts_.signed_refused, total, "a signed frame (signing is not supported)");
    return true;
  }
  Frame frame;
  frame.seq = p[4];
  frame.system_id = p[5];
  frame.component_id = p[6];
  frame.message_id = id;
  frame.payload.assign(p + kHeaderLength, p + kHeaderLength + length);
  out.push_back(std::move(frame));
  counts_.frames++;
  skip(total);
  return true;
}

}  // namespace mpcde::mavlink
