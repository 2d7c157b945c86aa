// A harness's starting corpus, made from recorded messages: `HARNESS --write-seeds DIR LOG...`
// writes seed inputs made of the messages of the run logs LOG into DIR and exits (tools/mpcde
// fuzz does this before it fuzzes).
#pragma once

#include "mpcde/depth_image_t.hpp"
#include "mpcde/rgb_image_t.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "records.hpp"

#include <lcm/lcm-cpp.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mpcde::fuzz {

// A 16 x 12 camera image of CHANNEL ("DEPTH" or "RGB") at UTIME, camera at POSE; empty otherwise.
inline std::vector<uint8_t> synthetic_image(const std::string& channel, int64_t utime,
                                            const pose_t& pose) {
  camera_intrinsics_t k{};
  k.width = 16;
  k.height = 12;
  k.fx = k.fy = 8;
  k.cx = 8;
  k.cy = 6;
  if (channel == "DEPTH") {
    depth_image_t m{};
    m.utime = utime;
    m.intrinsics = k;
    m.camera_pose = pose;
    m.min_range_m = 0.2f;
    m.max_range_m = 10;
    m.num_pixels = k.width * k.height;
    m.depth_m.assign(m.num_pixels, 3.0f);
    return encode_message(m);
  }
  if (channel == "RGB") {
    rgb_image_t m{};
    m.utime = utime;
    m.intrinsics = k;
    m.camera_pose = pose;
    m.encoding = rgb_image_t::ENCODING_RGB8;
    m.num_bytes = k.width * k.height * 3;
    m.data.assign(m.num_bytes, 90);
    return encode_message(m);
  }
  return {};
}

struct LoggedMessage {
  std::string channel;  // without the log's "D<n>/" prefix
  std::vector<uint8_t> bytes;
};

// Every message of the logs at PATHS, in order; throws std::runtime_error if one cannot be read.
inline std::vector<LoggedMessage> read_logs(const std::vector<std::string>& paths) {
  std::vector<LoggedMessage> messages;
  for (const std::string& path : paths) {
    lcm::LogFile log(path, "r");
    if (!log.good()) throw std::runtime_error("cannot read " + path);
    while (const lcm::LogEvent* e = log.readNextEvent()) {
      std::string channel = e->channel;
      const std::size_t slash = channel.find('/');
      if (slash != std::string::npos) channel = channel.substr(slash + 1);
      const auto* bytes = static_cast<const uint8_t*>(e->data);
      messages.push_back({channel, {bytes, bytes + e->datalen}});
    }
  }
  return messages;
}

// The utime of an encoded message: every mpcde type has it first, after the 8-byte fingerprint.
inline int64_t wire_utime(const std::vector<uint8_t>& bytes) {
  uint64_t v = 0;
  for (std::size_t i = 8; i < 16 && i < bytes.size(); ++i) v = v << 8 | bytes[i];
  return int64_t(v);
}

inline void write_file(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// `HARNESS --write-seeds DIR LOG...`: DIR and the logs, or nothing when not asked.
struct SeedRequest {
  std::string dir;
  std::vector<std::string> logs;
};
inline std::optional<SeedRequest> seed_request(int argc, char** argv) {
  if (argc < 3 || std::string(argv[1]) != "--write-seeds") return std::nullopt;
  return SeedRequest{argv[2], {argv + 3, argv + argc}};
}

// A harness's LLVMFuzzerInitialize: when asked for seeds, WRITE writes them and the process
// ends; otherwise fuzzing goes on.
template <class Write>
int write_seeds_if_asked(int* argc, char*** argv, Write write) {
  if (const auto request = seed_request(*argc, *argv)) {
    write(*request);
    std::exit(0);
  }
  return 0;
}

// A module harness's seeds: the logged messages on CHANNELS as records, a few dozen per file,
// with synthetic camera images every 0.1 s for the channels that carry them.
inline void write_module_seeds(const std::vector<std::string>& channels, const SeedRequest& request) {
  constexpr int kRecordsPerFile = 40;
  int files = 0, in_file = 0;
  std::string seed;
  auto flush = [&] {
    if (!seed.empty()) write_file(request.dir + "/seed" + std::to_string(files++), seed);
    seed.clear();
    in_file = 0;
  };
  pose_t level{};
  level.orientation[0] = 1;
  auto add_images = [&](int64_t utime) {
    for (std::size_t c = 0; c < channels.size(); ++c) {
      const std::vector<uint8_t> image = synthetic_image(channels[c], utime, level);
      if (!image.empty()) append_record(seed, c, image);
    }
  };
  int64_t last_image_utime = 0;
  for (const LoggedMessage& m : read_logs(request.logs)) {
    const auto it = std::find(channels.begin(), channels.end(), m.channel);
    if (it == channels.end()) continue;
    append_record(seed, std::size_t(it - channels.begin()), m.bytes);
    if (const int64_t utime = wire_utime(m.bytes); utime - last_image_utime >= 100000) {
      last_image_utime = utime;
      add_images(utime);
    }
    if (++in_file == kRecordsPerFile) flush();
  }
  // The detector's inputs are images alone, which no log records.
  for (int k = 0; k < 20; ++k) add_images(1000000 + 40000 * k);
  flush();
}

}  // namespace mpcde::fuzz
