#include "mpcde/logs/log_reader.hpp"

#include <stdexcept>

namespace mpcde::logs {
namespace {

constexpr uint32_t kSyncWord = 0xEDA1DA01;
// A single message is at most what LCM can carry over udpm; anything larger is damage.
constexpr int32_t kMaxDataBytes = 256 * 1024 * 1024;
constexpr int32_t kMaxChannelBytes = 255;

uint64_t big_endian(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

LogReader::LogReader(const std::string& path) : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw std::runtime_error(path + ": cannot open the log");
}

std::optional<LogEvent> LogReader::fail(const std::string& what) {
  problem_ = path_ + ": " + what + " at byte " + std::to_string(offset_) + " (after " +
             std::to_string(events_read_) + " good events)";
  return std::nullopt;
}

std::optional<LogEvent> LogReader::next() {
  if (!problem_.empty()) return std::nullopt;
  uint8_t header[28];
  in_.read(reinterpret_cast<char*>(header), sizeof header);
  const std::streamsize got = in_.gcount();
  if (got == 0) return std::nullopt;  // clean end
  if (got < std::streamsize(sizeof header)) return fail("truncated event header");
  if (big_endian(header, 4) != kSyncWord) return fail("no event sync word");
  LogEvent event;
  event.eventnum = int64_t(big_endian(header + 4, 8));
  event.utime = int64_t(big_endian(header + 12, 8));
  const int32_t channel_len = int32_t(big_endian(header + 20, 4));
  const int32_t data_len = int32_t(big_endian(header + 24, 4));
  if (channel_len <= 0 || channel_len > kMaxChannelBytes) return fail("bad channel length");
  if (data_len < 0 || data_len > kMaxDataBytes) return fail("bad data length");
  event.channel.resize(std::size_t(channel_len));
  event.data.resize(std::size_t(data_len));
  in_.read(event.channel.data(), channel_len);
  in_.read(reinterpret_cast<char*>(event.data.data()), data_len);
  if (in_.gcount() != data_len || !in_) return fail("truncated event '" + event.channel + "'");
  offset_ += sizeof header + std::size_t(channel_len) + std::size_t(data_len);
  ++events_read_;
  return event;
}

std::optional<std::string> strip_prefix(const std::string& event_channel, const std::string& prefix) {
  const std::string head = prefix + "/";
  if (event_channel.rfind(head, 0) != 0) return std::nullopt;
  return event_channel.substr(head.size());
}

std::pair<int, std::string> drone_channel(const std::string& event_channel) {
  const auto slash = event_channel.find('/');
  if (slash == std::string::npos || slash < 2 || slash > 4 || event_channel[0] != 'D') return {0, event_channel};
  int id = 0;
  for (std::size_t i = 1; i < slash; ++i) {
    if (event_channel[i] < '0' || event_channel[i] > '9') return {0, event_channel};
    id = 10 * id + (event_channel[i] - '0');
  }
  if (id == 0) return {0, event_channel};
  return {id, event_channel.substr(slash + 1)};
}

}  // namespace mpcde::logs
