// The fuzz inputs' format: a sequence of messages, each [channel index: 1 byte][size: 2 bytes,
// little-endian][size bytes of payload]. The index is taken modulo the harness's channel count;
// a size past the input's end takes what is left. The corpus maker writes the same format.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace mpcde::fuzz {

struct Record {
  std::size_t channel;  // index into the harness's channel list
  const uint8_t* data;
  int size;
};

inline std::vector<Record> split_records(const uint8_t* data, std::size_t size,
                                         std::size_t channels) {
  std::vector<Record> records;
  std::size_t at = 0;
  while (channels > 0 && at + 3 <= size) {
    const std::size_t channel = data[at] % channels;
    std::size_t length = std::size_t(data[at + 1]) | std::size_t(data[at + 2]) << 8;
    at += 3;
    if (length > size - at) length = size - at;
    records.push_back({channel, data + at, int(length)});
    at += length;
  }
  return records;
}

inline void append_record(std::string& out, std::size_t channel, const std::vector<uint8_t>& bytes) {
  const std::size_t length = bytes.size() < 0xffff ? bytes.size() : 0xffff;
  out.push_back(char(channel));
  out.push_back(char(length & 0xff));
  out.push_back(char(length >> 8));
  out.append(reinterpret_cast<const char*>(bytes.data()), length);
}

}  // namespace mpcde::fuzz
