#include "mpcde/runtime/bus.hpp"

#include <gtest/gtest.h>

#include <cstdlib>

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
