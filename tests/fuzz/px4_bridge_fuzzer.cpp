// libFuzzer harness of the PX4 bridge against the simulator's MAVLink test vehicle, over an
// in-memory link. Each input is records (records.hpp) on five channels: 0 bytes to the bridge as
// from the vehicle, 1 bytes to the test vehicle as from the bridge, 2 SETPOINT, 3 MISSION and
// 4 FLIGHT_COMMAND on the drone's bus. After each record 10 ms pass, in which the vehicle sends
// its telemetry and estimate (it stands where it is told to fly: no physics), both sides answer,
// and a planner's SETPOINT follows the bridge's ODOMETRY. Besides the sanitizers' findings it
// aborts when the bridge publishes an ODOMETRY or OFFBOARD_STATE with a value that is not finite
// or sends the vehicle a setpoint that is not, or the vehicle is told to fly one.
// `fuzz_px4_bridge --write-seeds DIR` writes its starting corpus: a mission flown from the ground,
// every message of the codec both ways, and a land command.
#include "mpcde/flight_command_t.hpp"
#include "mpcde/mavlink/link.hpp"
#include "mpcde/offboard_state_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/px4_bridge/px4_bridge_module.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/sim/mavlink_test_vehicle.hpp"
#include "records.hpp"
#include "seed_corpus.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

namespace mv = mpcde::mavlink;
constexpr std::size_t kChannels = 5;
constexpr int64_t kTickUs = 10000;

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "fuzz px4_bridge: %s\n", what.c_str());
  std::abort();
}

template <class... T> bool finite(const T&... values) { return (std::isfinite(double(values)) && ...); }

struct Watch {
  std::optional<mpcde::odometry_t> odometry;
  void on_odometry(const lcm::ReceiveBuffer* b, const std::string&) {
    const auto m = mpcde::decode_message<mpcde::odometry_t>(b->data, int(b->data_size));
    if (!m) fail("an ODOMETRY that does not decode");
    for (int k = 0; k < 3; ++k) {
      if (!finite(m->pose.position[k], m->velocity[k], m->angular_velocity[k])) fail("an ODOMETRY not finite");
    }
    odometry = *m;
  }
  void on_state(const lcm::ReceiveBuffer* b, const std::string&) {
    const auto m = mpcde::decode_message<mpcde::offboard_state_t>(b->data, int(b->data_size));
    if (!m || m->state.empty()) fail("an OFFBOARD_STATE without a state");
  }
};

struct Harness {
  mpcde::Bus bus{"memq://"};
  std::pair<std::unique_ptr<mv::Link>, std::unique_ptr<mv::Link>> ends = mv::memory_link_pair();
  mpcde::px4_bridge::Px4BridgeModule bridge{mpcde::ModuleContext{bus, 1, 0}, mpcde::px4_bridge::Params{},
                                            *ends.first};
  mpcde::sim::MavlinkTestVehicle vehicle{mpcde::sim::TestVehicleParams{}, Eigen::Vector3d(0, 0, 0.25), 0.0};
  mv::MessageParser vehicle_parser;
  mv::Encoder vehicle_encoder{1, 1};
  Eigen::Vector3d position{0, 0, 0.25};
  int64_t now = 0;
  Watch watch;

  Harness() {
    bus.lcm().subscribe(mpcde::channels::kOdometry, &Watch::on_odometry, &watch);
    bus.lcm().subscribe(mpcde::channels::kOffboardState, &Watch::on_state, &watch);
  }

  void to_vehicle(const std::vector<uint8_t>& bytes) {
    std::vector<mv::Message> replies;
    for (const auto& r : vehicle_parser.feed(bytes.data(), bytes.size())) {
      if (const auto* sp = std::get_if<mv::SetPositionTargetLocalNed>(&r.message)) {
        if (!finite(sp->x, sp->y, sp->z, sp->vx, sp->vy, sp->vz, sp->afx, sp->afy, sp->afz, sp->yaw, sp->yaw_rate)) {
          fail("a setpoint not finite sent to the vehicle");
        }
      }
      vehicle.receive(now, r.message, replies);
    }
    for (const auto& r : replies) ends.second->send(vehicle_encoder.encode(r));
  }

  void tick() {
    now += kTickUs;
    std::vector<mv::Message> out = vehicle.telemetry(now);
    mpcde::sim::TestVehicleEstimate e;
    e.utime = now;
    e.position = position;
    out.push_back(vehicle.odometry(e));
    for (const auto& m : out) ends.second->send(vehicle_encoder.encode(m));
    for (int round = 0; round < 4; ++round) {
      bridge.poll_link();
      bus.drain();
      to_vehicle(ends.second->receive());
    }
    if (watch.odometry) {  // a planner holding where the drone is, as flight_bridge hovers
      mpcde::setpoint::Setpoint sp;
      for (int k = 0; k < 3; ++k) sp.position[k] = watch.odometry->pose.position[k] + 0.1;
      const auto msg = mpcde::setpoint::to_message(sp, now);
      bus.lcm().publish(mpcde::channels::kSetpoint, &msg);
      bus.drain();
    }
    const mpcde::setpoint::Setpoint flown = vehicle.command(now, position, 0.0, 0.0);
    if (!flown.position.allFinite() || !flown.velocity.allFinite() || !std::isfinite(flown.yaw)) {
      fail("the vehicle was told to fly a setpoint not finite");
    }
    position = flown.position;
  }

  void feed(const mpcde::fuzz::Record& r) {
    const std::vector<uint8_t> bytes(r.data, r.data + r.size);
    switch (r.channel) {
      case 0: ends.second->send(bytes); break;
      case 1: to_vehicle(bytes); break;
      case 2: bus.lcm().publish(mpcde::channels::kSetpoint, r.data, unsigned(r.size)); break;
      case 3: bus.lcm().publish(mpcde::channels::kMission, r.data, unsigned(r.size)); break;
      default: bus.lcm().publish(mpcde::channels::kFlightCommand, r.data, unsigned(r.size)); break;
    }
    bus.drain();
    tick();
  }
};

template <class Msg> std::vector<uint8_t> lcm_bytes(const Msg& m) { return mpcde::encode_message(m); }

void write_seeds(const std::string& dir) {
  mpcde::mission_v3_t mission{};
  mission.utime = 20000;
  mission.goal[0] = 3;
  mission.goal[2] = 1.2;
  mission.goal_tolerance_m = 0.5;
  mission.max_velocity_mps = 1;
  mission.max_acceleration_mps2 = 2;
  mission.max_yaw_rate_rad_s = 2;
  mission.swarm_clearance_m = 0.7;
  std::string flight;
  mpcde::fuzz::append_record(flight, 3, lcm_bytes(mission));
  for (int k = 0; k < 300; ++k) mpcde::fuzz::append_record(flight, 2 + 2 * (k % 2), {});  // empty: rejected
  mpcde::fuzz::write_file(dir + "/seed0", flight);
  // Every message this codec knows, both ways.
  std::string frames;
  mv::Encoder encoder(1, 1);
  const std::vector<mv::Message> all = {mv::Heartbeat{}, mv::SysStatus{}, mv::CommandLong{}, mv::CommandAck{},
                                        mv::SetPositionTargetLocalNed{}, mv::PositionTargetLocalNed{},
                                        mv::LocalPositionNed{}, mv::AttitudeQuaternion{}, mv::Odometry{},
                                        mv::ExtendedSysState{}, mv::StatusText{}};
  for (const auto& m : all) {
    mpcde::fuzz::append_record(frames, 0, encoder.encode(m));
    mpcde::fuzz::append_record(frames, 1, encoder.encode(m));
  }
  mpcde::fuzz::write_file(dir + "/seed1", frames);
  mpcde::flight_command_t land{};
  land.utime = 30000;
  land.command = mpcde::flight_command_t::COMMAND_LAND;
  std::string landing;
  mpcde::fuzz::append_record(landing, 3, lcm_bytes(mission));
  for (int k = 0; k < 250; ++k) mpcde::fuzz::append_record(landing, 2, {});
  mpcde::fuzz::append_record(landing, 4, lcm_bytes(land));
  mpcde::fuzz::write_file(dir + "/seed2", landing);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) {
  spdlog::set_level(spdlog::level::off);
  if (const auto request = mpcde::fuzz::seed_request(*argc, *argv)) {
    write_seeds(request->dir);
    std::exit(0);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Harness h;
  for (const mpcde::fuzz::Record& r : mpcde::fuzz::split_records(data, size, kChannels)) h.feed(r);
  return 0;
}
