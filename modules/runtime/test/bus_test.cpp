#include "mpcde/runtime/bus.hpp"

#include "mpcde/runtime/channels.hpp"

#include <gtest/gtest.h>

#include "raw_datagram.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <thread>
#include <vector>

using mpcde::BusError;
using mpcde::BusLayout;

TEST(BusLayout, EveryDroneHasItsOwnPort) {
  BusLayout layout;
  layout.base_port = 7100;
  EXPECT_EQ(layout.world_url(), "udpm://239.255.76.67:7100?ttl=0");
  EXPECT_EQ(layout.drone_url(1), "udpm://239.255.76.67:7101?ttl=0");
  EXPECT_EQ(layout.drone_url(6), "udpm://239.255.76.67:7106?ttl=0");
  EXPECT_THROW(layout.drone_url(0), BusError);
}

TEST(ResolveBusUrl, CommandLineThenEnvironmentThenError) {
  unsetenv("LCM_DEFAULT_URL");
  EXPECT_THROW(mpcde::resolve_bus_url(std::nullopt), BusError);
  setenv("LCM_DEFAULT_URL", "memq://", 1);
  EXPECT_EQ(mpcde::resolve_bus_url(std::nullopt), "memq://");
  EXPECT_EQ(mpcde::resolve_bus_url(std::string("udpm://239.255.76.67:7101?ttl=0")),
            "udpm://239.255.76.67:7101?ttl=0");
  unsetenv("LCM_DEFAULT_URL");
}

TEST(CheckMulticastRoute, RefusesBusesThatCouldLeaveTheHost) {
  EXPECT_NO_THROW(mpcde::check_multicast_route("memq://"));
  EXPECT_THROW(mpcde::check_multicast_route("udpm://239.255.76.67:7101?ttl=1"), BusError);
  for (const char* leaky : {"?ttl=0x1", "?ttl=01", "?ttl=0&ttl=1", "?recv_buf_size=1&ttl=00",
                            "?ttl=", "?attl=0", "?ttl=0.5"}) {
    EXPECT_THROW(mpcde::check_multicast_route(std::string("udpm://239.255.76.67:7101") + leaky), BusError)
        << leaky;
  }
  EXPECT_THROW(mpcde::check_multicast_route("udpm://not-an-ip:7101?ttl=0"), BusError);
}

TEST(BusLayout, DroneListsAreRangesAndIdsEachOnce) {
  EXPECT_EQ(mpcde::parse_drone_list("1-6"), (std::vector<int>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(mpcde::parse_drone_list("5,1-3,2"), (std::vector<int>{5, 1, 2, 3}));
  EXPECT_EQ(mpcde::parse_drone_list("250"), (std::vector<int>{250}));
  for (const char* bad : {"", "1-", "-3", "0-3", "3-1", "x", "1,,2", "251", "1-2x"}) {
    EXPECT_THROW(mpcde::parse_drone_list(bad), mpcde::BusError) << bad;
  }
}

TEST(StreamUrl, AStreamIsTheBusPortPlusItsOffsetWithRoomForImages) {
  long most = 0;
  std::ifstream("/proc/sys/net/core/rmem_max") >> most;
  ASSERT_GT(most, 0);
  const std::string buffer = "recv_buf_size=" + std::to_string(std::min(most, 4l << 20));
  EXPECT_EQ(mpcde::stream_url("udpm://239.255.76.67:7671?ttl=0", 250), "udpm://239.255.76.67:7921?ttl=0&" + buffer);
  EXPECT_EQ(mpcde::stream_url("udpm://239.255.76.67:7671", 500), "udpm://239.255.76.67:8171?" + buffer);
  EXPECT_EQ(mpcde::stream_url("udpm://239.255.76.67:7671?ttl=0&recv_buf_size=65536", 250),
            "udpm://239.255.76.67:7921?ttl=0&recv_buf_size=65536");  // the bus's own choice
  EXPECT_EQ(mpcde::stream_url("memq://", 250), "memq://");  // one instance carries every channel
  EXPECT_THROW(mpcde::stream_url("udpm://239.255.76.67:65300?ttl=0", 500), BusError);
  for (const char* bad : {"udpm://239.255.76.67?ttl=0", "udpm://239.255.76.67:?ttl=0",
                          "udpm://239.255.76.67:7x1?ttl=0", "udpm://239.255.76.67:1234567"}) {
    EXPECT_THROW(mpcde::stream_url(bad, 250), BusError) << bad;
  }
}

TEST(BusLayout, NoStreamPortIsAnotherBusOrAVehiclePort) {
  BusLayout layout;
  std::set<int> bus_ports{layout.base_port}, stream_ports;
  for (int id = 1; id <= 250; ++id) {
    bus_ports.insert(layout.base_port + id);
    bus_ports.insert(layout.mavlink_port(id));
  }
  for (const mpcde::channels::ChannelSpec& spec : mpcde::channels::registry()) {
    if (spec.port_offset == 0) continue;
    EXPECT_EQ(spec.bus, mpcde::channels::BusKind::kDrone) << spec.name;
    for (int id = 1; id <= 250; ++id) {
      const int port = layout.base_port + id + spec.port_offset;
      EXPECT_EQ(bus_ports.count(port), 0u) << spec.name << " of drone " << id;
      EXPECT_TRUE(stream_ports.insert(port).second) << spec.name << " of drone " << id;
    }
  }
  EXPECT_EQ(stream_ports.size(), 750u) << "DEPTH, RGB and LOCAL_MAP have ports of their own";
}

namespace {

struct Heard {
  std::vector<std::string> channels;
  void on_message(const lcm::ReceiveBuffer*, const std::string& channel) { channels.push_back(channel); }
};

// Handles what BUS's ports and OTHER have received within about 300 ms.
void settle(mpcde::Bus& bus, lcm::LCM& other) {
  for (int i = 0; i < 30; ++i) {
    bus.handle_one(5);
    other.handleTimeout(5);
  }
}

}  // namespace

TEST(Bus, ImagesGoOnTheirOwnPortsAndOnlyTheirReadersHearThem) {
  const std::string url = "udpm://239.255.76.67:7991?ttl=0";
  try {
    mpcde::check_multicast_route(url);
  } catch (const BusError& e) {
    GTEST_SKIP() << e.what();
  }
  mpcde::Bus reader(url), publisher(url);
  lcm::LCM bystander(url);  // a module that reads no images: the bus's port only
  Heard read, bystood;
  for (const char* channel : {mpcde::channels::kRgb, mpcde::channels::kOdometry}) {
    for (lcm::LCM* l : reader.listeners_of(channel)) l->subscribe(channel, &Heard::on_message, &read);
  }
  EXPECT_EQ(reader.listeners_of(mpcde::channels::kOdometry).size(), 1u);
  bystander.subscribe(".*", &Heard::on_message, &bystood);
  const uint8_t payload[4] = {1, 2, 3, 4};
  EXPECT_NE(&publisher.publisher_of(mpcde::channels::kRgb), &publisher.lcm());
  EXPECT_EQ(&publisher.publisher_of(mpcde::channels::kOdometry), &publisher.lcm());
  publisher.publisher_of(mpcde::channels::kRgb).publish(mpcde::channels::kRgb, payload, 4);
  publisher.publisher_of(mpcde::channels::kOdometry).publish(mpcde::channels::kOdometry, payload, 4);
  // An image played back onto the bus's own port (lcm-logplayer) still reaches its reader.
  publisher.lcm().publish(mpcde::channels::kRgb, payload, 4);
  settle(reader, bystander);
  std::sort(read.channels.begin(), read.channels.end());
  EXPECT_EQ(read.channels, (std::vector<std::string>{"ODOMETRY", "RGB", "RGB"}));
  std::sort(bystood.channels.begin(), bystood.channels.end());
  EXPECT_EQ(bystood.channels, (std::vector<std::string>{"ODOMETRY", "RGB"}))
      << "the bystander hears the image played onto the bus's port, not the one on the stream's";
  // A drain takes what every port holds.
  read.channels.clear();
  publisher.publisher_of(mpcde::channels::kRgb).publish(mpcde::channels::kRgb, payload, 4);
  publisher.lcm().publish(mpcde::channels::kOdometry, payload, 4);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(reader.drain(), 2);
  std::sort(read.channels.begin(), read.channels.end());
  EXPECT_EQ(read.channels, (std::vector<std::string>{"ODOMETRY", "RGB"}));
}

TEST(Bus, OnMemqEveryChannelIsOnOneInstance) {
  mpcde::Bus bus("memq://");
  Heard heard;
  const std::vector<lcm::LCM*> listeners = bus.listeners_of(mpcde::channels::kRgb);
  ASSERT_EQ(listeners.size(), 1u);
  EXPECT_EQ(listeners[0], &bus.lcm());
  EXPECT_EQ(&bus.publisher_of(mpcde::channels::kDepth), &bus.lcm());
  bus.lcm().subscribe(".*", &Heard::on_message, &heard);
  const uint8_t payload[4] = {1, 2, 3, 4};
  bus.publisher_of(mpcde::channels::kDepth).publish(mpcde::channels::kDepth, payload, 4);
  EXPECT_EQ(bus.drain(), 1);
  EXPECT_EQ(heard.channels, (std::vector<std::string>{"DEPTH"}));
}

TEST(Bus, APortItsStreamsCannotHaveIsRefusedAtOnce) {
  EXPECT_THROW(mpcde::Bus("udpm://239.255.76.67:65300?ttl=0"), BusError);
  EXPECT_NO_THROW(mpcde::Bus("udpm://239.255.76.67:7991?ttl=0"));
}

namespace {

int thread_count() {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task")) n += entry.is_directory();
  return n;
}

}  // namespace

// Read directly, a bus takes LCM's own datagrams (short and fragmented, on the bus's port and a
// stream's) without LCM's receive thread, and refuses a datagram that is not LCM's.
TEST(Bus, ReadDirectlyItHearsWhatLcmSendsWithoutItsThread) {
  const std::string url = "udpm://239.255.76.67:7993?ttl=0";
  try {
    mpcde::check_multicast_route(url);
  } catch (const BusError& e) {
    GTEST_SKIP() << e.what();
  }
  const int threads = thread_count();
  mpcde::Bus reader(url, mpcde::Bus::Reading::kDirect);
  std::map<std::string, std::vector<std::vector<uint8_t>>> heard;
  auto keep = [&](const std::string& channel, const void* data, int size) {
    const auto* bytes = static_cast<const uint8_t*>(data);
    heard[channel].emplace_back(bytes, bytes + size);
  };
  reader.subscribe(mpcde::channels::kOdometry, keep);
  const int rgb = reader.subscribe(mpcde::channels::kRgb, keep);
  EXPECT_EQ(thread_count(), threads) << "no receive thread";

  lcm::LCM publisher(url), stream(mpcde::stream_url(url, mpcde::channels::find(mpcde::channels::kRgb)->port_offset));
  std::vector<uint8_t> small(120), image(300000);
  for (std::size_t i = 0; i < image.size(); ++i) image[i] = uint8_t(i * 31 + (i >> 9));
  for (std::size_t i = 0; i < small.size(); ++i) small[i] = uint8_t(i);
  publisher.publish(mpcde::channels::kOdometry, small.data(), unsigned(small.size()));
  publisher.publish(mpcde::channels::kTracks, small.data(), unsigned(small.size()));  // not read
  stream.publish(mpcde::channels::kRgb, image.data(), unsigned(image.size()));       // 5 fragments
  publisher.publish(mpcde::channels::kRgb, small.data(), unsigned(small.size()));   // played back
  const char garbage[] = "not an LCM datagram";
  mpcde::test::send_raw_datagram(7993, garbage, sizeof garbage);

  for (int i = 0; i < 100 && (heard[mpcde::channels::kRgb].size() < 2 || heard[mpcde::channels::kOdometry].empty()); ++i) {
    reader.handle_one(20);
  }
  ASSERT_EQ(heard[mpcde::channels::kOdometry].size(), 1u);
  EXPECT_EQ(heard[mpcde::channels::kOdometry][0], small);
  ASSERT_EQ(heard[mpcde::channels::kRgb].size(), 2u);
  EXPECT_TRUE(heard[mpcde::channels::kRgb][0] == image || heard[mpcde::channels::kRgb][1] == image);
  EXPECT_TRUE(heard[mpcde::channels::kRgb][0] == small || heard[mpcde::channels::kRgb][1] == small);
  EXPECT_EQ(heard.count(mpcde::channels::kTracks), 0u);
  EXPECT_FALSE(reader.handle_one(50));
  EXPECT_EQ(reader.malformed_datagrams(), 1);
  EXPECT_EQ(thread_count(), threads);

  // Unsubscribed, a channel is no longer handed out.
  reader.unsubscribe(rgb);
  heard.clear();
  stream.publish(mpcde::channels::kRgb, image.data(), unsigned(image.size()));
  publisher.publish(mpcde::channels::kOdometry, small.data(), unsigned(small.size()));
  for (int i = 0; i < 50 && heard[mpcde::channels::kOdometry].empty(); ++i) reader.handle_one(20);
  EXPECT_EQ(heard[mpcde::channels::kOdometry].size(), 1u);
  EXPECT_EQ(heard.count(mpcde::channels::kRgb), 0u);
}
