// libFuzzer harness of the direct bus reading's parser (mpcde/runtime/lcm_wire.hpp): the input is
// a run of datagrams, each a sender byte, a big-endian 16-bit length and the datagram. Besides
// the sanitizers' findings it aborts when a message it hands out breaks what LCM allows: a
// channel name of 1-63 characters without a NUL, a size within the 64 MB it accepts.
// `fuzz_lcm_wire --write-seeds DIR LOG...` writes its starting corpus: the logged messages as
// LCM sends them, whole and in fragments.
#include "mpcde/runtime/lcm_wire.hpp"
#include "seed_corpus.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace {

using mpcde::lcm_wire::Reassembler;

void append_be(std::string& out, uint32_t value, int bytes) {
  for (int k = bytes - 1; k >= 0; --k) out.push_back(char(value >> (8 * k)));
}

// A record of the harness's input: SENDER's datagram of HEADER fields and BODY.
void record(std::string& out, uint8_t sender, const std::string& datagram) {
  out.push_back(char(sender));
  append_be(out, uint32_t(datagram.size()), 2);
  out += datagram;
}

// CHANNEL's message BYTES as LCM's datagrams: one whole, or fragments of at most PIECE bytes.
std::vector<std::string> datagrams(uint32_t sequence, const std::string& channel,
                                   const std::vector<uint8_t>& bytes, std::size_t piece) {
  const std::string body(bytes.begin(), bytes.end());
  if (piece == 0) {
    std::string d;
    append_be(d, mpcde::lcm_wire::kShortMagic, 4);
    append_be(d, sequence, 4);
    return {d + channel + '\0' + body};
  }
  const std::size_t count = std::max<std::size_t>(1, (body.size() + piece - 1) / piece);
  std::vector<std::string> out;
  for (std::size_t k = 0; k < count; ++k) {
    std::string d;
    append_be(d, mpcde::lcm_wire::kFragmentMagic, 4);
    append_be(d, sequence, 4);
    append_be(d, uint32_t(body.size()), 4);
    append_be(d, uint32_t(k * piece), 4);
    append_be(d, uint32_t(k), 2);
    append_be(d, uint32_t(count), 2);
    out.push_back(d + (k == 0 ? channel + '\0' : "") + body.substr(k * piece, piece));
  }
  return out;
}

void write_seeds(const mpcde::fuzz::SeedRequest& request) {
  int files = 0;
  std::string seed;
  uint32_t sequence = 0;
  for (const mpcde::fuzz::LoggedMessage& m : mpcde::fuzz::read_logs(request.logs)) {
    if (m.bytes.size() > 20000) continue;
    const std::size_t piece = sequence % 3 == 0 ? std::max<std::size_t>(1, m.bytes.size() / 3) : 0;
    for (const std::string& d : datagrams(sequence, m.channel, m.bytes, piece)) {
      record(seed, uint8_t(sequence % 2), d);
    }
    if (++sequence % 8 == 0) {
      mpcde::fuzz::write_file(request.dir + "/seed" + std::to_string(files++), seed);
      seed.clear();
    }
    if (files == 200) break;
  }
  if (!seed.empty()) mpcde::fuzz::write_file(request.dir + "/seed" + std::to_string(files), seed);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  return mpcde::fuzz::write_seeds_if_asked(argc, argv, [](const mpcde::fuzz::SeedRequest& r) { write_seeds(r); });
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  Reassembler reader;
  std::size_t at = 0;
  while (at + 3 <= size) {
    const uint64_t sender = data[at];
    const std::size_t length = std::min<std::size_t>(size - at - 3, std::size_t(data[at + 1]) << 8 | data[at + 2]);
    mpcde::lcm_wire::MessageView message;
    if (reader.add(data + at + 3, length, sender, &message)) {
      const bool named = !message.channel.empty() && message.channel.size() <= mpcde::lcm_wire::kMaxChannel &&
                         message.channel.find('\0') == std::string::npos;
      if (!named || message.size > mpcde::lcm_wire::kMaxMessage || (message.size > 0 && !message.data)) {
        std::fprintf(stderr, "fuzz lcm_wire: a message LCM would not send\n");
        std::abort();
      }
      volatile uint8_t touch = message.size > 0 ? message.data[message.size - 1] : 0;  // readable
      (void)touch;
    }
    at += 3 + length;
  }
  return 0;
}
