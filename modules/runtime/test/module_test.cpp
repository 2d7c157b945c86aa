#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/depth_image_t.hpp"
#include "mpcde/odometry_t.hpp"

#include <gtest/gtest.h>

#include "raw_datagram.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

using namespace mpcde;

namespace {

// Echoes the z of every odometry message; refuses NaN positions.
class EchoModule : public Module {
 public:
  explicit EchoModule(ModuleContext context) : Module("echo", context) {
    subscribe("ODOMETRY", &EchoModule::on_odometry);
    subscribe("DEPTH", &EchoModule::on_depth);
  }
  std::vector<double> heard;
  int depth_images = 0;

 private:
  void on_odometry(const odometry_t& msg) {
    if (!is_finite(msg.pose)) throw BadInput("non-finite pose");
    if (std::abs(quaternion_norm_error(msg.pose)) > 1e-3) warn("non-unit quaternion");
    heard.push_back(msg.pose.position[2]);
    publish("ECHO", msg);
  }
  void on_depth(const depth_image_t&) { ++depth_images; }
};

odometry_t odometry_at(int64_t utime, double z) {
  odometry_t msg{};
  msg.utime = utime;
  msg.pose = make_pose({0, 0, z}, Eigen::Quaterniond::Identity());
  return msg;
}

void send(Bus& bus, const odometry_t& msg) { bus.lcm().publish("ODOMETRY", &msg); }

// COUNT odometry messages at 100 Hz from T on (z = 1); returns the stamp after the last.
int64_t send_steady(Bus& bus, int64_t t, int count) {
  for (int k = 0; k < count; ++k, t += 10000) send(bus, odometry_at(t, 1.0));
  return t;
}

void send_depth(Bus& bus, int64_t utime) {
  depth_image_t image{};
  image.utime = utime;
  bus.lcm().publish("DEPTH", &image);
}

struct StatusCollector {
  std::vector<module_status_t> seen;
  void on_status(const lcm::ReceiveBuffer*, const std::string&, const module_status_t* msg) {
    seen.push_back(*msg);
  }
};

}  // namespace

TEST(Module, DecodesAndHandlesValidMessages) {
  Bus bus("memq://");
  EchoModule echo({bus, 3});
  send(bus, odometry_at(1000, 1.5));
  send(bus, odometry_at(2000, 1.6));
  EXPECT_GE(bus.drain(), 2);
  ASSERT_EQ(echo.heard.size(), 2u);
  EXPECT_DOUBLE_EQ(echo.heard[1], 1.6);
  EXPECT_EQ(echo.now_utime(), 2000);
  EXPECT_EQ(echo.status().messages_received, 2);
  EXPECT_EQ(echo.status().messages_rejected, 0);
}

TEST(Module, GarbageAndTruncatedMessagesAreCountedNotFatal) {
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  const char garbage[] = "definitely not an odometry_t";
  bus.lcm().publish("ODOMETRY", garbage, sizeof garbage);

  odometry_t valid = odometry_at(5000, 2.0);
  std::vector<uint8_t> bytes(valid.getEncodedSize());
  valid.encode(bytes.data(), 0, int(bytes.size()));
  bus.lcm().publish("ODOMETRY", bytes.data(), unsigned(bytes.size() / 2));  // truncated
  bus.lcm().publish("ODOMETRY", bytes.data(), 0);                            // empty
  bus.drain();
  EXPECT_TRUE(echo.heard.empty());
  EXPECT_EQ(echo.status().messages_rejected, 3);
  EXPECT_NE(echo.status().last_error.find("ODOMETRY: undecodable odometry_t"), std::string::npos);
  EXPECT_EQ(echo.status().health, module_status_t::HEALTH_DEGRADED);

  bus.lcm().publish("ODOMETRY", &valid);
  bus.drain();
  EXPECT_EQ(echo.heard.size(), 1u) << "the module keeps working after bad input";
}

TEST(Module, CorruptArrayLengthIsRejectedWithoutAllocating) {
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  depth_image_t image{};
  image.utime = 10;
  set_array(image.depth_m, image.num_pixels, std::vector<float>(4, 1.0f));
  std::vector<uint8_t> bytes(image.getEncodedSize());
  image.encode(bytes.data(), 0, int(bytes.size()));
  // num_pixels sits just before the 4 floats at the end: claim two billion pixels.
  const std::size_t count_at = bytes.size() - 4 * sizeof(float) - 4;
  const uint8_t huge[4] = {0x7f, 0xff, 0xff, 0xff};
  std::memcpy(&bytes[count_at], huge, 4);
  bus.lcm().publish("DEPTH", bytes.data(), unsigned(bytes.size()));
  depth_image_t decoded;
  EXPECT_LT(decoded.decode(bytes.data(), 0, int(bytes.size())), 0);
  EXPECT_EQ(decoded.depth_m.capacity(), 0u) << "the decoder sized the array from a corrupt length";
  const uint8_t negative[4] = {0xff, 0xff, 0xff, 0xfe};
  std::memcpy(&bytes[count_at], negative, 4);
  bus.lcm().publish("DEPTH", bytes.data(), unsigned(bytes.size()));
  bus.drain();
  EXPECT_EQ(echo.depth_images, 0);
  EXPECT_EQ(echo.status().messages_rejected, 2);
}

TEST(Module, InvalidContentIsRejectedAndRepairsAreWarned) {
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  odometry_t bad = odometry_at(100, 1.0);
  bad.pose.position[0] = std::nan("");
  bus.lcm().publish("ODOMETRY", &bad);
  odometry_t odd = odometry_at(200, 1.0);
  odd.pose.orientation[0] = 2.0;
  bus.lcm().publish("ODOMETRY", &odd);
  bus.drain();
  EXPECT_EQ(echo.status().messages_rejected, 1);
  EXPECT_EQ(echo.status().warnings, 1);
  EXPECT_EQ(echo.heard.size(), 1u);
}

TEST(Module, StampsFarFromModuleTimeOrOutOfRangeAreRejected) {
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  send(bus, odometry_at(5000000, 1.0));
  send(bus, odometry_at(5000000 + 3600000000LL, 1.1));  // an hour ahead
  send(bus, odometry_at(std::numeric_limits<int64_t>::max(), 1.2));
  send(bus, odometry_at(-1, 1.3));
  send(bus, odometry_at(5010000, 1.4));
  bus.drain();
  EXPECT_EQ(echo.heard, (std::vector<double>{1.0, 1.4}));
  EXPECT_EQ(echo.now_utime(), 5010000);  // module time goes on from the good stamps
  EXPECT_EQ(echo.status().messages_rejected, 3);
  EXPECT_NE(echo.status().last_error.find("ODOMETRY: utime -1 out of range"), std::string::npos);
  // Half a second ahead or behind a stamp is on the clock; beyond, it is not.
  send(bus, odometry_at(5010000 + 400000, 1.5));
  send(bus, odometry_at(5010000 + 400000 - 600000, 1.6));
  send(bus, odometry_at(5010000 + 400000 + 3000000, 1.7));
  bus.drain();
  EXPECT_EQ(echo.heard.back(), 1.5);
  EXPECT_EQ(echo.status().messages_rejected, 5);
  EXPECT_NE(echo.status().last_error.find("3.0 s ahead of module time"), std::string::npos);
}

TEST(Module, OneStampLeadingTheOtherInputsWaitsForASecondInput) {
  // A stamp 1.5 s ahead on one of two inputs (a corrupt one: the fault suite's corrupt5) does not
  // move module time; the true stamps after it are heard. When both inputs resume 1.5 s ahead
  // (a sensor dropout), the second confirms the first and module time moves on.
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  int64_t t = send_steady(bus, 1000000, 10);
  send(bus, odometry_at(t + 1500000, 9.0));
  t = send_steady(bus, t, 10);
  bus.drain();
  EXPECT_EQ(echo.heard.size(), 20u);
  EXPECT_EQ(std::count(echo.heard.begin(), echo.heard.end(), 9.0), 0);
  EXPECT_EQ(echo.now_utime(), t - 10000);
  EXPECT_EQ(echo.status().messages_rejected, 1);
  EXPECT_NE(echo.status().last_error.find("1.5 s ahead of module time"), std::string::npos);

  const int64_t resumed = t + 1500000;
  send(bus, odometry_at(resumed, 2.0));  // rejected until the depth image confirms it
  send_depth(bus, resumed + 20000);
  send(bus, odometry_at(resumed + 30000, 3.0));
  bus.drain();
  EXPECT_EQ(echo.heard.back(), 3.0);
  EXPECT_EQ(echo.depth_images, 1);
  EXPECT_EQ(echo.now_utime(), resumed + 30000);
  EXPECT_EQ(echo.status().messages_rejected, 2);
  EXPECT_EQ(echo.status().warnings, 1);
  EXPECT_FALSE(echo.clock_reset_requested());
}

TEST(Module, AModuleOfOneInputTakesALeadOfUpToTwoSeconds) {
  // Its clock stops when its one input pauses: what comes after the pause is on time.
  class OneInput : public Module {
   public:
    explicit OneInput(ModuleContext context) : Module("one", context) {
      subscribe("ODOMETRY", &OneInput::on_odometry);
    }
    int heard = 0;

   private:
    void on_odometry(const odometry_t&) { ++heard; }
  };
  Bus bus("memq://");
  OneInput one({bus, 1});
  send(bus, odometry_at(1000000, 1.0));
  send(bus, odometry_at(2900000, 1.0));
  send(bus, odometry_at(2910000, 1.0));
  bus.drain();
  EXPECT_EQ(one.heard, 3);
  EXPECT_EQ(one.status().messages_rejected, 0);
}

TEST(Module, AGlitchedStampCannotCaptureModuleTime) {
  // Odometry at 100 Hz; one message stamped 10 s ahead, then a glitching source: every other
  // message 10 s ahead for a second. None moves module time; every true one is heard.
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  int64_t t = send_steady(bus, 1000000, 10);
  send(bus, odometry_at(t + 10000000, 9.0));
  for (int k = 0; k < 100; ++k, t += 10000) {
    send(bus, odometry_at(t, 1.0));
    if (k % 2) send(bus, odometry_at(t + 10000000, 9.0));
  }
  bus.drain();
  EXPECT_EQ(echo.heard.size(), 110u);
  EXPECT_EQ(std::count(echo.heard.begin(), echo.heard.end(), 9.0), 0);
  EXPECT_EQ(echo.now_utime(), t - 10000);
  EXPECT_EQ(echo.status().messages_rejected, 51);
  EXPECT_EQ(echo.status().warnings, 0);
  EXPECT_FALSE(echo.clock_reset_requested());
}

TEST(Module, InputResumingLongAfterAGapIsTakenUpOnceItsClockIsConfirmed) {
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  send(bus, odometry_at(1000000, 1.0));
  // The input stops for a minute, then comes: odometry at 100 Hz, depth at 20 Hz. Rejected
  // until five stamps in a row span 0.1 s of their own time on both channels (the eleventh
  // odometry), then module time jumps to it.
  const int64_t resumed = 61000000;
  for (int k = 0; k <= 150; ++k) {
    send(bus, odometry_at(resumed + k * 10000, 2.0));
    if (k % 5 == 2) send_depth(bus, resumed + k * 10000);
  }
  bus.drain();
  EXPECT_EQ(echo.status().messages_rejected, 10 + 2);
  EXPECT_EQ(echo.heard.size(), 1u + 141u);
  EXPECT_EQ(echo.now_utime(), resumed + 150 * 10000);
  EXPECT_EQ(echo.status().warnings, 1);
  EXPECT_NE(echo.status().last_error.find("module time jumps"), std::string::npos);
  EXPECT_FALSE(echo.clock_reset_requested());
}

TEST(Module, AClockResetBehindModuleTimeAsksForAFreshModule) {
  Bus bus("memq://");
  EchoModule echo({bus, 1});
  for (int k = 0; k < 10; ++k) send(bus, odometry_at(60000000 + k * 10000, 1.0));
  // Four stamps a minute back are glitches; a steady stream there is a restarted clock.
  for (int k = 0; k < 4; ++k) send(bus, odometry_at(1000000 + k * 10000, 2.0));
  send(bus, odometry_at(60100000, 1.0));
  bus.drain();
  EXPECT_FALSE(echo.clock_reset_requested());
  // Odometry alone a minute back: one source gone wrong, not the clock; never taken.
  for (int k = 0; k < 20; ++k) send(bus, odometry_at(2000000 + k * 10000, 2.0));
  bus.drain();
  EXPECT_FALSE(echo.clock_reset_requested());
  // Odometry and depth there: the inputs' clock went back.
  for (int k = 0; k < 20; ++k) {
    send(bus, odometry_at(3000000 + k * 10000, 2.0));
    send_depth(bus, 3000000 + k * 10000 + 5000);
  }
  bus.drain();
  EXPECT_TRUE(echo.clock_reset_requested());
  EXPECT_EQ(echo.heard.size(), 11u);  // nothing of the old clock's after it went back
  EXPECT_EQ(echo.now_utime(), 60100000);
  EXPECT_EQ(echo.status().messages_rejected, 4 + 20 + 40);
  EXPECT_EQ(echo.status().warnings, 1);
  EXPECT_NE(echo.status().last_error.find("afresh"), std::string::npos);
}

TEST(Module, PublishesStatusEverySecondOfModuleTime) {
  Bus bus("memq://");
  EchoModule echo({bus, 2});
  StatusCollector collector;
  bus.lcm().subscribe(echo.status_channel(), &StatusCollector::on_status, &collector);
  EXPECT_EQ(echo.status_channel(), "STATUS_ECHO");
  for (int i = 0; i <= 30; ++i) {
    send(bus, odometry_at(i * 100000, 1.0));  // 10 Hz for 3 s
    bus.drain();
  }
  ASSERT_EQ(collector.seen.size(), 4u);  // at 0, 1, 2 and 3 s
  EXPECT_EQ(collector.seen[1].utime, 1000000);
  EXPECT_EQ(collector.seen[3].drone_id, 2);
  EXPECT_EQ(collector.seen[3].module, "echo");
}

TEST(Module, ComputeLatencyDefersOutputsOnTheBus) {
  Bus bus("memq://");
  EchoModule echo({bus, 1, 45000});
  std::vector<int64_t> echoed;
  struct EchoListener {
    std::vector<int64_t>* out;
    void on_echo(const lcm::ReceiveBuffer*, const std::string&, const odometry_t* msg) {
      out->push_back(msg->utime);
    }
  } listener{&echoed};
  bus.lcm().subscribe("ECHO", &EchoListener::on_echo, &listener);
  send(bus, odometry_at(1000000, 1.0));
  bus.drain();
  EXPECT_TRUE(echoed.empty());
  EXPECT_TRUE(bus.has_deferred());
  EXPECT_EQ(bus.release_due(1044999), 0);
  EXPECT_EQ(bus.release_due(1045000), 1);
  bus.drain();
  EXPECT_EQ(echoed, std::vector<int64_t>{1000000});
}

// Read directly, a datagram the bus refuses is the module's lost input: counted in its status,
// with why, and the input after it still handled.
TEST(Module, ADatagramItsBusRefusesIsCountedInItsStatus) {
  const std::string url = "udpm://239.255.76.67:7995?ttl=0";
  try {
    check_multicast_route(url);
  } catch (const BusError& e) {
    GTEST_SKIP() << e.what();
  }
  Bus bus(url, Bus::Reading::kDirect);
  EchoModule module(ModuleContext{bus, 1});
  const char garbage[] = "LC0";
  test::send_raw_datagram(7995, garbage, sizeof garbage);
  lcm::LCM publisher(url);
  const odometry_t odometry = odometry_at(1000, 2.5);
  publisher.publish("ODOMETRY", &odometry);
  for (int i = 0; i < 50 && module.heard.empty(); ++i) bus.handle_one(20);
  ASSERT_EQ(module.heard, std::vector<double>{2.5});
  module.publish_status();  // the status counts it by the time it is published, once
  module.publish_status();
  EXPECT_EQ(module.status().messages_rejected, 1);
  EXPECT_NE(module.status().last_error.find("datagram refused"), std::string::npos) << module.status().last_error;
}
