// MAVLink 2 framing, written from the protocol's specification (mavlink.io, "Packet
// Serialization"): the frame, its CRC-16/MCRF4XX seeded with each message's CRC_EXTRA, the
// truncation of a payload's trailing zero bytes, and a byte-stream parser that resynchronises
// after garbage. Signing is not supported: a signed frame is counted and refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::mavlink {

constexpr uint8_t kMagicV2 = 0xFD;
constexpr uint8_t kMagicV1 = 0xFE;
constexpr std::size_t kHeaderLength = 10;     // magic .. msgid
constexpr std::size_t kChecksumLength = 2;
constexpr std::size_t kSignatureLength = 13;
constexpr uint8_t kIncompatSigned = 0x01;     // MAVLINK_IFLAG_SIGNED, the only one defined

// CRC-16/MCRF4XX (X.25 polynomial 0x1021 reflected, seed 0xFFFF), as MAVLink accumulates it.
uint16_t crc_accumulate(uint8_t byte, uint16_t crc);
uint16_t crc16(const uint8_t* data, std::size_t size, uint16_t crc = 0xFFFF);

// One frame as it was on the wire, its checksum verified; the payload is as sent (perhaps
// truncated), and a message's decoder pads it with zeros.
struct Frame {
  uint8_t seq = 0;
  uint8_t system_id = 0;
  uint8_t component_id = 0;
  uint32_t message_id = 0;
  std::vector<uint8_t> payload;
};

// The wire bytes of a frame carrying PAYLOAD (its full length; trailing zeros are cut here,
// keeping at least one byte, as the specification asks).
std::vector<uint8_t> frame_bytes(const Frame& frame, uint8_t crc_extra);

// What a parser threw away, by cause; every byte it skips is in one of these.
struct ParseCounts {
  int64_t frames = 0;            // good frames of known messages
  int64_t bad_checksum = 0;      // a known message whose checksum did not match
  int64_t unknown_message = 0;   // a message id this codec does not decode, skipped whole: a vehicle
                                 // streams many, so they are ignored, not refused
  int64_t signed_refused = 0;    // signed frames: signing is not supported
  int64_t mavlink1 = 0;          // MAVLink 1 frames: this side speaks MAVLink 2 only
  int64_t bad_flags = 0;         // an incompatibility flag this codec does not know
  int64_t garbage_bytes = 0;     // bytes outside any frame
  // What was refused as bad input (unknown message ids are not).
  int64_t rejected() const { return bad_checksum + signed_refused + mavlink1 + bad_flags; }
};

// Splits a byte stream (a serial line, or datagrams one after another) into frames. CRC_EXTRA
// answers the CRC_EXTRA of a message id, nullopt for one it does not know.
class FrameParser {
 public:
  using CrcExtraOf = std::function<std::optional<uint8_t>(uint32_t message_id)>;
  explicit FrameParser(CrcExtraOf crc_extra_of);

  // Appends the frames BYTES complete to OUT; a frame's start may wait for the next call.
  void feed(const uint8_t* bytes, std::size_t size, std::vector<Frame>& out);
  const ParseCounts& counts() const { return counts_; }
  // Why the last frame was thrown away ("" if none was).
  const std::string& last_problem() const { return last_problem_; }

 private:
  // One step over buffer_ from its start: a frame taken, bytes skipped, or false to wait for more.
  bool step(std::vector<Frame>& out);
  void skip(std::size_t bytes);
  void refuse(int64_t& counter, std::size_t bytes, std::string why);

  CrcExtraOf crc_extra_of_;
  std::vector<uint8_t> buffer_;
  std::size_t start_ = 0;
  ParseCounts counts_;
  std::string last_problem_;
};

}  // namespace mpcde::mavlink
