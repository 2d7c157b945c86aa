// libFuzzer harness of every message type's decoder: the first byte picks the type, the rest is
// the message. Besides the sanitizers' findings it aborts when what decodes does not survive
// encode -> decode -> encode byte for byte, or when its encoding is not a prefix of the input
// (LCM's encoding of a message is unique: decoding may only ignore trailing bytes).
// `fuzz_decode --write-seeds DIR LOG...` writes its starting corpus.
#include "mpcde/fields.hpp"  // generated: MPCDE_MESSAGE_TYPES(X), one X per type
#include "mpcde/runtime/decoding.hpp"
#include "seed_corpus.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace {

template <class T>
std::vector<uint8_t> encoded(const T& msg) {
  std::vector<uint8_t> bytes(msg.getEncodedSize());
  if (msg.encode(bytes.data(), 0, int(bytes.size())) != int(bytes.size())) {
    std::fprintf(stderr, "fuzz decode: %s re-encodes short\n", T::getTypeName());
    std::abort();
  }
  return bytes;
}

template <class T>
void check(const uint8_t* data, int size) {
  const auto msg = mpcde::decode_message<T>(data, size);
  if (!msg) return;
  const std::vector<uint8_t> bytes = encoded(*msg);
  const auto again = mpcde::decode_message<T>(bytes.data(), int(bytes.size()));
  if (!again || encoded(*again) != bytes || bytes.size() > std::size_t(size) ||
      std::memcmp(bytes.data(), data, bytes.size()) != 0) {
    std::fprintf(stderr, "fuzz decode: %s does not survive a round trip\n", T::getTypeName());
    std::abort();
  }
}

template <class T>
bool decodes(const std::vector<uint8_t>& bytes) {
  return mpcde::decode_message<T>(bytes.data(), int(bytes.size())).has_value();
}

struct Type {
  void (*check)(const uint8_t*, int);
  bool (*decodes)(const std::vector<uint8_t>&);
};
#define MPCDE_FUZZ_TYPE_ENTRY(T) {&check<mpcde::T>, &decodes<mpcde::T>},
const Type kTypes[] = {MPCDE_MESSAGE_TYPES(MPCDE_FUZZ_TYPE_ENTRY)};
constexpr std::size_t kTypeCount = sizeof kTypes / sizeof kTypes[0];

// Seeds: up to 20 logged messages of each type, and a synthetic image of each camera's.
void write_seeds(const mpcde::fuzz::SeedRequest& request) {
  std::vector<int> written(kTypeCount, 0);
  std::vector<std::vector<uint8_t>> messages;
  for (const mpcde::fuzz::LoggedMessage& m : mpcde::fuzz::read_logs(request.logs)) {
    messages.push_back(m.bytes);
  }
  mpcde::pose_t level{};
  level.orientation[0] = 1;
  for (const char* camera : {"DEPTH", "RGB"}) {
    messages.push_back(mpcde::fuzz::synthetic_image(camera, 1000000, level));
  }
  for (const std::vector<uint8_t>& bytes : messages) {
    for (std::size_t t = 0; t < kTypeCount; ++t) {
      if (written[t] == 20 || !kTypes[t].decodes(bytes)) continue;
      std::string seed(1, char(t));
      seed.append(bytes.begin(), bytes.end());
      mpcde::fuzz::write_file(request.dir + "/seed" + std::to_string(t) + "_" +
                                  std::to_string(written[t]++), seed);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  return mpcde::fuzz::write_seeds_if_asked(argc, argv, [](const mpcde::fuzz::SeedRequest& request) { write_seeds(request); });
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  kTypes[data[0] % kTypeCount].check(data + 1, int(size - 1));
  return 0;
}
