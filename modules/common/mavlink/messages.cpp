#include "mpcde/mavlink/messages.hpp"

#include <algorithm>
#include <type_traits>

namespace mpcde::mavlink {
namespace {

// Little-endian field writer and reader over a payload (MAVLink's byte order).
template <class T>
using Bits = std::make_unsigned_t<
    std::conditional_t<std::is_floating_point_v<T>, std::conditional_t<sizeof(T) == 4, int32_t, int64_t>, T>>;

struct Writer {
  std::vector<uint8_t>& out;
  template <class T, std::size_t N> void operator()(const char* name, const std::array<T, N>& values) {
    for (const T& v : values) (*this)(name, v);
  }
  template <class T> void operator()(const char*, const T& value) {
    static_assert(std::is_arithmetic_v<T>);
    Bits<T> bits;
    std::memcpy(&bits, &value, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(uint8_t(bits >> (8 * i)));
  }
};

struct Reader {
  const std::vector<uint8_t>& in;  // zero-padded to full length
  std::size_t at = 0;
  template <class T, std::size_t N> void operator()(const char* name, std::array<T, N>& values) {
    for (T& v : values) (*this)(name, v);
  }
  template <class T> void operator()(const char*, T& value) {
    static_assert(std::is_arithmetic_v<T>);
    Bits<T> bits = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) bits |= Bits<T>(Bits<T>(in[at + i]) << (8 * i));
    at += sizeof(T);
    std::memcpy(&value, &bits, sizeof(T));
  }
};

struct Sizer {
  std::size_t size = 0;
  template <class T> void operator()(const char*, const T&) { size += sizeof(T); }
};

template <class M> std::size_t full_length() {
  M m;
  Sizer s;
  m.fields(s);
  return s.size;
}

template <class M> std::optional<Message> decode_as(const Frame& frame) {
  std::vector<uint8_t> padded = frame.payload;
  padded.resize(std::max(padded.size(), full_length<M>()), 0);
  M m;
  Reader r{padded};
  m.fields(r);
  return Message(m);
}

template <std::size_t I = 0> std::optional<Message> decode_by_id(const Frame& frame) {
  if constexpr (I == std::variant_size_v<Message>) {
    return std::nullopt;
  } else {
    using M = std::variant_alternative_t<I, Message>;
    if (frame.message_id == M::kId) return decode_as<M>(frame);
    return decode_by_id<I + 1>(frame);
  }
}

template <std::size_t I = 0> std::optional<uint8_t> extra_by_id(uint32_t id) {
  if constexpr (I == std::variant_size_v<Message>) {
    return std::nullopt;
  } else {
    using M = std::variant_alternative_t<I, Message>;
    if (id == M::kId) return M::kCrcExtra;
    return extra_by_id<I + 1>(id);
  }
}

}  // namespace

std::optional<uint8_t> crc_extra_of(uint32_t message_id) { return extra_by_id(message_id); }

std::optional<Message> decode(const Frame& frame) { return decode_by_id(frame); }

std::vector<uint8_t> payload_of(const Message& msg) {
  std::vector<uint8_t> out;
  std::visit([&](auto m) {
    Writer w{out};
    m.fields(w);
  }, msg);
  return out;
}

uint32_t id_of(const Message& msg) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kId; }, msg);
}

uint8_t crc_extra_of(const Message& msg) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kCrcExtra; }, msg);
}

const char* name_of(const Message& msg) {
  return std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kName; }, msg);
}

std::vector<uint8_t> Encoder::encode(const Message& msg) {
  Frame frame;
  frame.seq = seq_++;
  frame.system_id = system_id_;
  frame.component_id = component_id_;
  frame.message_id = id_of(msg);
  frame.payload = payload_of(msg);
  return frame_bytes(frame, crc_extra_of(msg));
}

std::vector<MessageParser::Received> MessageParser::feed(const uint8_t* bytes, std::size_t size) {
  std::vector<Frame> frames;
  frames_.feed(bytes, size, frames);
  std::vector<Received> out;
  for (const Frame& f : frames) {
    if (auto m = decode(f)) out.push_back({f.system_id, f.component_id, std::move(*m)});
  }
  return out;
}

}  // namespace mpcde::mavlink
