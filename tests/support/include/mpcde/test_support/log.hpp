// Writes LCM log files in tests: events numbered in order, messages encoded or raw bytes.
#pragma once

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace mpcde::testing {

class TestLog {
 public:
  // MODE "w" starts the file, "a" appends to it.
  explicit TestLog(const std::string& path, const char* mode = "w") : log_(path, mode) {}

  template <class Msg>
  void write(int64_t utime, const std::string& channel, const Msg& msg) {
    std::vector<uint8_t> bytes(std::size_t(msg.getEncodedSize()));
    msg.encode(bytes.data(), 0, int(bytes.size()));
    write_bytes(utime, channel, bytes);
  }

  void write_bytes(int64_t utime, const std::string& channel, const std::vector<uint8_t>& bytes) {
    lcm::LogEvent event;
    event.eventnum = events_++;
    event.timestamp = utime;
    event.channel = channel;
    event.datalen = int32_t(bytes.size());
    event.data = const_cast<uint8_t*>(bytes.data());
    log_.writeEvent(&event);
  }

 private:
  lcm::LogFile log_;
  int64_t events_ = 0;
};

}  // namespace mpcde::testing
