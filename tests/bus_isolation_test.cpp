// Communication denial is a property of the buses: traffic of drone 1's modules never reaches a
// subscriber on drone 2's bus, while the simulator, which opens every bus, hears both.
#include "mpcde/runtime/bus.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/odometry_t.hpp"

#include <gtest/gtest.h>

#include <map>

using namespace mpcde;

namespace {

struct Listener {
  std::map<std::string, int> heard;
  void on_any(const lcm::ReceiveBuffer*, const std::string& channel) { ++heard[channel]; }
};

// Stands for a drone module: it publishes only through the bus its context gives it.
class Talker : public Module {
 public:
  explicit Talker(ModuleContext context) : Module("talker", context) {}
  void say(const std::string& channel, int64_t utime) {
    odometry_t msg{};
    msg.utime = utime;
    msg.pose = make_pose(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
    publish(channel, msg);
  }
};

void pump(std::initializer_list<Bus*> buses, int rounds) {
  for (int i = 0; i < rounds; ++i) {
    for (Bus* b : buses) b->handle_one(10);
  }
}

}  // namespace

TEST(BusIsolation, DroneTrafficStaysOnItsOwnBus) {
  BusLayout layout;
  layout.base_port = 7840;
  ASSERT_NO_THROW(check_multicast_route(layout.drone_url(1)));

  Bus drone1(layout.drone_url(1));
  Bus drone2(layout.drone_url(2));
  Bus sim_on_1(layout.drone_url(1));
  Bus sim_on_2(layout.drone_url(2));
  Listener at_drone2, at_sim1, at_sim2, at_drone1;
  drone2.lcm().subscribe(".*", &Listener::on_any, &at_drone2);
  drone1.lcm().subscribe(".*", &Listener::on_any, &at_drone1);
  sim_on_1.lcm().subscribe(".*", &Listener::on_any, &at_sim1);
  sim_on_2.lcm().subscribe(".*", &Listener::on_any, &at_sim2);

  Talker talker1({drone1, 1});
  Talker talker2({drone2, 2});
  for (int i = 0; i < 5; ++i) {
    talker1.say("ODOMETRY_FROM_1", i);
    talker2.say("ODOMETRY_FROM_2", i);
    pump({&drone1, &drone2, &sim_on_1, &sim_on_2}, 3);
  }
  pump({&drone1, &drone2, &sim_on_1, &sim_on_2}, 20);

  EXPECT_EQ(at_sim1.heard["ODOMETRY_FROM_1"], 5);
  EXPECT_EQ(at_sim2.heard["ODOMETRY_FROM_2"], 5);
  EXPECT_EQ(at_drone2.heard.count("ODOMETRY_FROM_1"), 0u) << "drone 1's traffic reached drone 2";
  EXPECT_EQ(at_drone1.heard.count("ODOMETRY_FROM_2"), 0u) << "drone 2's traffic reached drone 1";
  EXPECT_EQ(at_sim1.heard.count("ODOMETRY_FROM_2"), 0u);
  EXPECT_EQ(at_drone2.heard["ODOMETRY_FROM_2"], 5) << "a bus hears itself";
}
