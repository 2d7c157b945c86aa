// Decoding received bytes as a message type in the receiver's hands (and its inverse, for those
// who hold, alter or publish a message's bytes themselves). LCM's typed subscribe
// decodes in its own dispatch, where what fails is printed to stderr and dropped uncounted, and
// what throws ends the process: every subscriber here decodes through this instead and counts.
#pragma once

#include <cstdint>
#include <exception>
#include <optional>
#include <vector>

namespace mpcde {

// DATA (SIZE bytes) as a T, or nullopt when they are not one; never throws.
template <class T>
std::optional<T> decode_message(const void* data, int size) {
  try {
    T msg;
    if (msg.decode(data, 0, size) >= 0) return msg;
  } catch (const std::exception&) {  // bad_alloc: a length field larger than memory
  }
  return std::nullopt;
}

// MSG's encoding, as LCM sends it (fingerprint first).
template <class T>
std::vector<uint8_t> encode_message(const T& msg) {
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  msg.encode(bytes.data(), 0, int(bytes.size()));
  return bytes;
}

}  // namespace mpcde
