// The datagrams here are built by hand from LCM 1.3's wire format (lcm_wire.hpp); the Bus tests
// read what LCM itself sends.
#include "mpcde/runtime/lcm_wire.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <string>
#include <vector>

using namespace mpcde::lcm_wire;

namespace {

using Bytes = std::vector<uint8_t>;

void put32(Bytes& b, uint32_t v) {
  for (int shift : {24, 16, 8, 0}) b.push_back(uint8_t(v >> shift));
}
void put16(Bytes& b, uint16_t v) {
  b.push_back(uint8_t(v >> 8));
  b.push_back(uint8_t(v));
}
void put_name(Bytes& b, const std::string& channel) {
  b.insert(b.end(), channel.begin(), channel.end());
  b.push_back(0);
}

Bytes short_message(uint32_t sequence, const std::string& channel, const Bytes& payload) {
  Bytes b;
  put32(b, kShortMagic);
  put32(b, sequence);
  put_name(b, channel);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

// PAYLOAD in COUNT fragments of about equal size, as LCM splits a message too long for one.
std::vector<Bytes> fragments(uint32_t sequence, const std::string& channel, const Bytes& payload,
                             int count) {
  std::vector<Bytes> out;
  const std::size_t step = (payload.size() + count - 1) / count;
  for (int k = 0; k < count; ++k) {
    const std::size_t begin = std::min(payload.size(), k * step), end = std::min(payload.size(), begin + step);
    Bytes b;
    put32(b, kFragmentMagic);
    put32(b, sequence);
    put32(b, uint32_t(payload.size()));
    put32(b, uint32_t(begin));
    put16(b, uint16_t(k));
    put16(b, uint16_t(count));
    if (k == 0) put_name(b, channel);
    b.insert(b.end(), payload.begin() + long(begin), payload.begin() + long(end));
    out.push_back(b);
  }
  return out;
}

Bytes pattern(std::size_t n, uint8_t seed) {
  Bytes b(n);
  for (std::size_t i = 0; i < n; ++i) b[i] = uint8_t(seed + i * 7 + (i >> 8));
  return b;
}

struct Read {
  std::string channel;
  Bytes data;
};

std::vector<Read> feed(Reassembler& r, const std::vector<Bytes>& datagrams, uint64_t sender = 1) {
  std::vector<Read> out;
  for (const Bytes& d : datagrams) {
    MessageView m;
    if (r.add(d.data(), d.size(), sender, &m)) out.push_back({m.channel, Bytes(m.data, m.data + m.size)});
  }
  return out;
}

}  // namespace

TEST(LcmWire, AShortMessageIsItsChannelAndPayload) {
  Reassembler r;
  const Bytes payload = pattern(300, 3);
  const auto read = feed(r, {short_message(7, "ODOMETRY", payload), short_message(8, "E", {})});
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].channel, "ODOMETRY");
  EXPECT_EQ(read[0].data, payload);
  EXPECT_EQ(read[1].channel, "E");
  EXPECT_TRUE(read[1].data.empty());
  EXPECT_EQ(r.malformed(), 0);
}

TEST(LcmWire, FragmentsMakeOneMessageInAnyOrderAndOnceWhenRepeated) {
  const Bytes payload = pattern(200000, 11);
  std::vector<Bytes> parts = fragments(5, "RGB", payload, 4);
  Reassembler in_order;
  auto read = feed(in_order, parts);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].channel, "RGB");
  EXPECT_EQ(read[0].data, payload);

  Reassembler shuffled;
  read = feed(shuffled, {parts[2], parts[3], parts[3], parts[0], parts[1]});
  ASSERT_EQ(read.size(), 1u) << "a repeated fragment does not complete the message early";
  EXPECT_EQ(read[0].data, payload);
  EXPECT_EQ(shuffled.malformed(), 0);
}

TEST(LcmWire, SendersAreReassembledApartAndANewMessageAbandonsAnUnfinishedOne) {
  const Bytes a = pattern(90000, 1), b = pattern(70000, 2), c = pattern(80000, 3);
  const auto fa = fragments(1, "DEPTH", a, 2), fb = fragments(1, "LOCAL_MAP", b, 2);
  const auto fc = fragments(2, "DEPTH", c, 2);
  Reassembler r;
  std::vector<Read> read;
  for (const auto& [d, sender] : std::vector<std::pair<Bytes, uint64_t>>{
           {fa[0], 10}, {fb[0], 20}, {fc[0], 10}, {fb[1], 20}, {fc[1], 10}, {fa[1], 10}}) {
    MessageView m;
    if (r.add(d.data(), d.size(), sender, &m)) read.push_back({m.channel, Bytes(m.data, m.data + m.size)});
  }
  // Sender 10's second message began before the first was whole: the first is dropped (as LCM
  // drops it), and its late fragment makes nothing.
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].channel, "LOCAL_MAP");
  EXPECT_EQ(read[0].data, b);
  EXPECT_EQ(read[1].channel, "DEPTH");
  EXPECT_EQ(read[1].data, c);
  EXPECT_GE(r.abandoned(), 1);
}

TEST(LcmWire, MalformedDatagramsAreCountedAndWhatFollowsIsStillRead) {
  std::vector<Bytes> bad;
  bad.push_back({0x4c, 0x43, 0x30});                           // shorter than a header
  bad.push_back(short_message(1, "X", {1}));
  bad.back()[3] = '9';                                         // another magic
  Bytes unterminated;
  put32(unterminated, kShortMagic);
  put32(unterminated, 1);
  for (char c : std::string("NO_NUL")) unterminated.push_back(uint8_t(c));
  bad.push_back(unterminated);
  bad.push_back(short_message(1, "", {1, 2}));                 // an empty name
  bad.push_back(short_message(1, std::string(64, 'C'), {1}));  // a name longer than LCM allows
  Bytes header_only;
  put32(header_only, kFragmentMagic);
  put32(header_only, 1);
  bad.push_back(header_only);                                  // a fragment's header cut short
  auto fragment = [](uint32_t size, uint32_t offset, uint16_t number, uint16_t count, std::size_t data) {
    Bytes b;
    put32(b, kFragmentMagic);
    put32(b, 9);
    put32(b, size);
    put32(b, offset);
    put16(b, number);
    put16(b, count);
    if (number == 0) put_name(b, "RGB");
    b.resize(b.size() + data, 0xAB);
    return b;
  };
  bad.push_back(fragment(1000, 0, 0, 0, 10));          // no fragments in the message
  bad.push_back(fragment(1000, 0, 2, 2, 10));          // a number not below the count
  bad.push_back(fragment(1000, 995, 1, 2, 10));        // past the message's end
  bad.push_back(fragment(kMaxMessage + 1, 0, 0, 2, 10));  // a size that would need 64 MB
  Reassembler r;
  EXPECT_TRUE(feed(r, bad).empty());
  EXPECT_EQ(r.malformed(), int64_t(bad.size()));
  EXPECT_FALSE(r.last_problem().empty());
  const Bytes payload = pattern(100000, 5);
  const auto read = feed(r, fragments(3, "RGB", payload, 2));
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(read[0].data, payload);
}
