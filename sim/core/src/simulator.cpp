#include "mpcde/sim/simulator.hpp"

#include "mpcde/depth_image_t.hpp"
#include "mpcde/procman_status_t.hpp"
#include "mpcde/flight_setpoint_t.hpp"
#include "mpcde/mission_v3_t.hpp"
#include "mpcde/rgb_image_t.hpp"
#include "mpcde/shared_trajectory_t.hpp"
#include "mpcde/world_obstacles_t.hpp"
#include "mpcde/world_truth_t.hpp"
#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/sim/attitude.hpp"
#include "mpcde/sim/comm_model.hpp"
#include "mpcde/sim/controller.hpp"
#include "mpcde/sim/drone_stack.hpp"
#include "mpcde/sim/files.hpp"
#include "mpcde/sim/metrics.hpp"
#include "mpcde/sim/observed_area.hpp"
#include "mpcde/sim/offboard_link.hpp"
#include "mpcde/sim/odometry_model.hpp"
#include "mpcde/sim/quadrotor.hpp"
#include "mpcde/mavlink/link.hpp"
#include "mpcde/px4_bridge/px4_bridge_module.hpp"
#include "mpcde/sim/mavlink_test_vehicle.hpp"
#include "mpcde/sim/worker_pool.hpp"

#include <lcm/lcm-cpp.hpp>
#include <poll.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <thread>
#include <tuple>

namespace mpcde::sim {
namespace {

constexpr int64_t kSecond = 1000000;

// A fixed-rate schedule in integer microseconds: fires at the first step at or after k / rate.
class Schedule {
 public:
  explicit Schedule(double rate_hz) : rate_hz_(rate_hz) {}
  bool due(int64_t utime) {
    if (rate_hz_ <= 0 || utime < next_) return false;
    ++count_;
    next_ = int64_t(std::llround(double(count_) * 1e6 / rate_hz_));
    return true;
  }

 private:
  double rate_hz_;
  int64_t count_ = 0;
  int64_t next_ = 0;
};

camera_intrinsics_t to_message(const Intrinsics& k) {
  camera_intrinsics_t m{};
  m.width = k.width;
  m.height = k.height;
  m.fx = k.fx;
  m.fy = k.fy;
  m.cx = k.cx;
  m.cy = k.cy;
  return m;
}

obstacle_t to_message(const Prism& p) {
  obstacle_t o{};
  o.z_min = p.z_min;
  o.z_max = p.z_max;
  o.center[0] = p.center.x();
  o.center[1] = p.center.y();
  o.radius = p.radius;
  if (p.shape == Prism::Shape::kCylinder) {
    o.shape = obstacle_t::SHAPE_CYLINDER;
  } else {
    o.shape = obstacle_t::SHAPE_POLYGON;
    std::vector<double> xs, ys;
    for (const auto& v : p.vertices) {
      xs.push_back(v.x());
      ys.push_back(v.y());
    }
    set_array(o.vertex_x, o.num_vertices, xs);
    o.vertex_y = ys;
  }
  return o;
}

}  // namespace

struct Simulator::Impl {
  struct Drone;
  // Identifies the bus a callback fired on: a drone's index, or -1 for the world bus.
  struct BusTag {
    Impl* sim;
    int drone;  // index into drones, -1 = world
  };

  // A drone flown through mpcde-px4-bridge (hosted) and the MAVLink test vehicle, over an
  // in-memory link: the same bytes as over UDP, in lock-step.
  struct MavlinkSide {
    std::unique_ptr<mavlink::Link> bridge_end, vehicle_end;
    std::unique_ptr<px4_bridge::Px4BridgeModule> bridge;
    MavlinkTestVehicle vehicle;
    mavlink::MessageParser parser;
    mavlink::Encoder encoder{1, 1};
  };

  // A message a drone's bus carried that the world records or acts on, kept while the drones
  // settle in parallel and heard after, in the order a serial settle would have heard it.
  struct Heard {
    int round;  // of the settle: a drone's bus is drained once per round
    std::string channel;
    std::vector<uint8_t> bytes;
  };

  struct Drone {
    DroneSpec spec;
    std::unique_ptr<Bus> bus;
    std::unique_ptr<BusTag> tag;
    Quadrotor quad;
    OdometryModel odometry;
    OffboardLink link;  // the setpoints the vehicle flies
    bool crashed = false;
    ObservedArea observed;
    std::mt19937_64 camera_rng;
    int64_t last_odometry_utime = 0;
    int64_t setpoints_rejected = 0;
    std::vector<std::unique_ptr<Module>> modules;
    // Live mode: each supervised command's restart count as its deputy last reported it.
    std::map<std::string, int32_t> restarts_heard;
    std::unique_ptr<MavlinkSide> mavlink;  // bridge: mavlink only
    int settle_round = 0;
    std::vector<Heard> heard;  // since the last hear_all()
  };

  // What each fault of the scenario has done, per fault (indices of scenario.faults), and per
  // drone (indices of drones) where it acts on each drone apart.
  struct FaultState {
    int64_t messages = 0, struck = 0;   // per-message kinds: messages it judged, and struck
    std::vector<int> left;              // clock_jump, nan: messages still to strike, per drone
    std::vector<double> killed_at_s, respawned_at_s;  // kill: NaN until it happens
    std::size_t module = 0;             // kill: its index in the pilot's stack (and Drone::modules)
  };

  Scenario scenario;
  RunOptions options;
  std::vector<FaultState> faults;
  nlohmann::json restarts = nlohmann::json::array();  // modules made afresh: note_restart()
  ProblemTally problems;  // every warning and rejected message of the hosted modules
  const std::vector<StackModule>* stack = nullptr;  // the pilot's modules (drone_stack)
  std::vector<std::mt19937_64> fault_rngs;  // per drone, apart from every other noise stream
  World world;
  CameraRenderer renderer;
  Intrinsics depth_intrinsics;
  Intrinsics rgb_intrinsics;
  Eigen::Isometry3d body_to_camera;
  Appearance appearance;
  CommRule comm;
  TrackingController controller;
  QuadrotorParams vehicle;
  std::vector<Drone> drones;
  // The drones' rendering and settling run on every core: each drone's work touches only its own
  // bus, modules and state.
  std::unique_ptr<WorkerPool> pool;
  std::unique_ptr<Bus> world_bus;
  std::unique_ptr<BusTag> world_tag;
  std::unique_ptr<lcm::LogFile> log;
  int64_t log_events = 0;
  int64_t now = 0;  // simulated time, us
  // Broadcast trajectories on their way under a baseline comm model: due time -> (drone, bytes).
  std::multimap<int64_t, std::pair<int, std::vector<uint8_t>>> in_flight;
  // Sensor messages a delay fault holds back: release time -> (drone index, channel, bytes).
  std::multimap<int64_t, std::tuple<std::size_t, std::string, std::vector<uint8_t>>> delayed;
  // A message a reorder fault holds until the next one on its drone's channel has gone.
  std::map<std::pair<std::size_t, std::string>, std::vector<uint8_t>> held_back;

  Impl(Scenario s, RunOptions o)
      : scenario(std::move(s)),
        options(std::move(o)),
        world(scenario.bounds, scenario.obstacles),
        renderer(scenario.camera.depth),
        depth_intrinsics(intrinsics_of(scenario.camera.depth)),
        body_to_camera(body_to_camera_optical()),
        appearance(Appearance::random(scenario.seed)),
        comm(scenario.comm, scenario.camera.depth.hfov_deg, scenario.camera.depth.vfov_deg),
        controller(ControllerGains{}, vehicle_params(scenario)),
        vehicle(vehicle_params(scenario)) {
    CameraSpec rgb = scenario.camera.depth;
    rgb.width = scenario.camera.rgb_width;
    rgb.height = scenario.camera.rgb_height;
    rgb_intrinsics = intrinsics_of(rgb);
  }

  static QuadrotorParams vehicle_params(const Scenario& s) {
    QuadrotorParams p;
    p.max_yaw_rate_rad_s = s.vehicle.max_yaw_rate_rad_s;
    return p;
  }

  std::string drone_url(const DroneSpec& d) const {
    return options.realtime ? options.layout.drone_url(d.id) : "memq://";
  }

  void open() {
    for (const FaultSpec& f : scenario.faults) {
      if (f.kind == FaultSpec::Kind::kKill && options.realtime) {
        // Live, modules are processes under procman: `mpcde-procman stop` kills one there.
        throw std::runtime_error("scenario: kill faults are injected in batch mode only");
      }
    }

    stack = &drone_stack(scenario.pilot);
    const std::size_t threads = options.threads > 0 ? options.threads : std::max(1u, std::thread::hardware_concurrency());
    pool = std::make_unique<WorkerPool>(std::min(scenario.drones.size(), threads));
    std::filesystem::create_directories(options.out_dir);
    write_file_atomically(options.out_dir + "/params.yaml",
                          "# The parameters every module of this run ran with, on every drone: each module's\n"
                          "# defaults, then the scenario's modules: block.\n" +
                              stack_params_yaml(scenario.pilot, scenario.module_params) + bridge_params_yaml());
    const std::string log_path = options.out_dir + "/run.lcmlog";
    log = std::make_unique<lcm::LogFile>(log_path, "w");
    if (!log->good()) throw std::runtime_error("cannot write " + log_path);

    world_bus = std::make_unique<Bus>(options.realtime ? options.layout.world_url() : "memq://");
    world_tag = std::make_unique<BusTag>(BusTag{this, -1});
    world_bus->lcm().subscribeFunction(".*", &Impl::on_message, world_tag.get());

    drones.reserve(scenario.drones.size());
    for (std::size_t i = 0; i < scenario.drones.size(); ++i) {
      const DroneSpec& spec = scenario.drones[i];
      const uint64_t seed = scenario.seed * 1000003ULL + uint64_t(spec.id);
      const bool via_mavlink = spec.via_mavlink();
      drones.push_back(Drone{spec,
                             std::make_unique<Bus>(drone_url(spec)),
                             std::make_unique<BusTag>(BusTag{this, int(i)}),
                             Quadrotor(vehicle, Quadrotor::hovering_at(via_mavlink ? ground_below(spec.start) : spec.start,
                                                                       spec.yaw, vehicle)),
                             OdometryModel(scenario.odometry, seed),
                             OffboardLink(hover_setpoint(spec)),
                             false,
                             ObservedArea(scenario.bounds),
                             std::mt19937_64(seed ^ 0x9e3779b97f4a7c15ULL),
                             0,
                             0,
                             {},
                             {},
                             {},
                             0,
                             {}});
      Drone& d = drones.back();
      fault_rngs.emplace_back(seed ^ 0xfa0170fa0170ULL);
      if (options.realtime) check_multicast_route(d.bus->url());
      d.bus->lcm().subscribeFunction(".*", &Impl::on_message, d.tag.get());
      // Live, the streams travel on ports of their own, which this process hears only to log them.
      for (const channels::ChannelSpec* stream : channels::streams()) {
        if (!scenario.logs(stream->name)) continue;
        for (lcm::LCM* lcm : d.bus->listeners_of(stream->name)) {
          if (lcm != &d.bus->lcm()) lcm->subscribeFunction(stream->name, &Impl::on_message, d.tag.get());
        }
      }
      if (!options.realtime) {
        d.modules = host_drone_stack(scenario.pilot, *d.bus, spec.id, scenario.latency_s,
                                     scenario.module_params, &problems);
        if (options.extra_modules) {
          for (auto& m : options.extra_modules(*d.bus, spec.id)) d.modules.push_back(std::move(m));
        }
      }
      if (via_mavlink) {
        // Batch: the bridge hosted here, over memory; live: its process (the drone's deputy runs
        // it) reaches this vehicle over UDP on loopback.
        std::unique_ptr<mavlink::Link> bridge_end, vehicle_end;
        if (options.realtime) {
          vehicle_end = mavlink::open_link("udp://:" + std::to_string(options.layout.mavlink_port(spec.id)));
        } else {
          std::tie(bridge_end, vehicle_end) = mavlink::memory_link_pair();
        }
        d.mavlink.reset(new MavlinkSide{std::move(bridge_end), std::move(vehicle_end), nullptr,
                                        MavlinkTestVehicle(TestVehicleParams{}, ground_below(spec.start), spec.yaw),
                                        {}, mavlink::Encoder(1, 1)});
        if (!options.realtime) {
          d.mavlink->bridge = std::make_unique<px4_bridge::Px4BridgeModule>(
              ModuleContext{*d.bus, spec.id, 0, &problems}, px4_bridge_params(scenario.module_params),
              *d.mavlink->bridge_end);
        }
      }
    }
    for (const FaultSpec& f : scenario.faults) {
      FaultState state;
      if (f.kind == FaultSpec::Kind::kKill) {
        state.module = std::size_t(std::find_if(stack->begin(), stack->end(),
                                                [&](const StackModule& m) { return m.name == f.target; }) -
                                   stack->begin());
      }
      state.left.assign(drones.size(), f.messages);
      state.killed_at_s.assign(drones.size(), std::nan(""));
      state.respawned_at_s.assign(drones.size(), std::nan(""));
      faults.push_back(state);
    }
  }

  // The PX4 bridge's section of params.yaml, when a drone flies through it.
  std::string bridge_params_yaml() const {
    if (!scenario.any_via_mavlink()) return "";
    std::string yaml;
    px4_bridge_params(scenario.module_params, &yaml, 2);
    return std::string(kPx4BridgeModule) + ":\n" + yaml;
  }

  // Where a drone flown through the test vehicle stands before takeoff: under its start, its
  // centre a radius and 10 cm of landing gear above the floor: no contact with the bounds, and
  // clear of the floor by the planner's obstacle clearance, so that it plans from the ground.
  Eigen::Vector3d ground_below(const Eigen::Vector3d& start) const {
    return {start.x(), start.y(), scenario.bounds.min.z() + scenario.vehicle.radius_m + 0.1};
  }

  static Setpoint hover_setpoint(const DroneSpec& spec) {
    Setpoint sp;
    sp.position = spec.start;
    sp.velocity = sp.acceleration = sp.jerk = Eigen::Vector3d::Zero();
    sp.yaw = spec.yaw;
    sp.yaw_rate = 0;
    return sp;
  }

  // Every message on every bus passes here. The world bus's are recorded at once; a drone's, which
  // may arrive on a worker thread, are kept if the world records or acts on them (hear_all).
  static void on_message(const lcm::ReceiveBuffer* buffer, const std::string& channel, BusTag* tag) {
    Impl& sim = *tag->sim;
    if (tag->drone < 0) {
      sim.record(*tag, channel, buffer->data, buffer->data_size);
      return;
    }
    Drone& drone = sim.drones[std::size_t(tag->drone)];
    if (!sim.scenario.logs(channel) && !acted_on(channel)) return;
    const auto* data = static_cast<const uint8_t*>(buffer->data);
    drone.heard.push_back({drone.settle_round, channel, std::vector<uint8_t>(data, data + buffer->data_size)});
  }

  // The drone channels the world acts on (hear()), whether the log keeps them or not.
  static bool acted_on(const std::string& channel) {
    return channel == channels::kSetpoint || channel == channels::kSwarmTrajectoryOut ||
           channel == channels::kProcmanStatus;
  }

  // What the drones' buses carried since the last call, in round order and, within a round, in
  // drone order: recorded, and acted on where the world must react.
  void hear_all() {
    std::vector<std::size_t> next(drones.size(), 0);
    for (bool left = true; left;) {
      left = false;
      int round = std::numeric_limits<int>::max();
      for (std::size_t i = 0; i < drones.size(); ++i) {
        if (next[i] < drones[i].heard.size()) round = std::min(round, drones[i].heard[next[i]].round);
      }
      for (std::size_t i = 0; i < drones.size(); ++i) {
        for (; next[i] < drones[i].heard.size() && drones[i].heard[next[i]].round == round; ++next[i]) {
          hear(i, drones[i].heard[next[i]]);
          left = true;
        }
      }
    }
    for (Drone& d : drones) d.heard.clear();
  }

  void hear(std::size_t i, const Heard& h) {
    Drone& drone = drones[i];
    record(*drone.tag, h.channel, h.bytes.data(), h.bytes.size());
    lcm::ReceiveBuffer buffer{const_cast<uint8_t*>(h.bytes.data()), uint32_t(h.bytes.size()), now};
    if (h.channel == channels::kSetpoint) {
      if (!drone.mavlink) apply_setpoint(drone, &buffer);  // else the bridge takes it
    } else if (h.channel == channels::kSwarmTrajectoryOut) {
      broadcast(int(i), &buffer);
    } else if (h.channel == channels::kProcmanStatus) {
      note_respawns(drone, &buffer);
    }
  }

  // A module made afresh during the run, for result.json's "restarts".
  void note_restart(const Drone& d, const std::string& module, const std::string& cause) {
    restarts.push_back({{"drone", d.spec.id},
                        {"module", module},
                        {"at_s", utime_to_seconds(now)},
                        {"cause", cause}});
  }

  // Live mode: the respawns a drone's deputy reports (its commands' restart counts going up).
  void note_respawns(Drone& d, const lcm::ReceiveBuffer* buffer) {
    const auto status = decode_message<procman_status_t>(buffer->data, int(buffer->data_size));
    if (!status) return;  // the deputy's own CLI counts what it cannot read; nothing flies on it
    for (const process_status_t& c : status->commands) {
      int32_t& heard = d.restarts_heard[c.name];
      for (; heard < c.restarts; ++heard) {
        note_restart(d, c.name, "respawned by its deputy after exit code " +
                                    std::to_string(c.exit_code) + " (negative: the signal)");
      }
    }
  }

  void record(const BusTag& tag, const std::string& channel, const void* data, std::size_t size) {
    if (!scenario.logs(channel)) return;
    lcm::LogEvent event;
    event.eventnum = log_events++;
    event.timestamp = now;
    event.channel = (tag.drone < 0 ? std::string("WORLD") : "D" + std::to_string(drones[std::size_t(tag.drone)].spec.id)) +
                    "/" + channel;
    event.datalen = int32_t(size);
    event.data = const_cast<void*>(data);
    log->writeEvent(&event);
  }

  void apply_setpoint(Drone& drone, const lcm::ReceiveBuffer* buffer) {
    flight_setpoint_t msg{};
    std::optional<Setpoint> sp;
    if (msg.decode(buffer->data, 0, int(buffer->data_size)) >= 0) sp = setpoint::from_message(msg);
    if (!sp) {
      // The flight controller ignores what it cannot fly and keeps the last good setpoint.
      if (++drone.setpoints_rejected <= 10) {
        spdlog::warn("sim: drone {} sent an invalid setpoint; keeping the last one", drone.spec.id);
      }
      return;
    }
    if (drone.link.holding()) {
      spdlog::info("sim: drone {}: setpoints again at {:.2f} s", drone.spec.id, utime_to_seconds(now));
    }
    drone.link.receive(*sp, msg.utime);
  }

  // A drone offered its trajectory: deliver it to the others as the comm model allows.
  void broadcast(int sender, const lcm::ReceiveBuffer* buffer) {
    if (scenario.comm.model == CommModel::kDenied) return;
    // The receivers' optimisers judge what arrives; only bytes that are no trajectory stay here.
    if (!decode_message<shared_trajectory_t>(buffer->data, int(buffer->data_size))) return;
    const Eigen::Vector3d from = drones[std::size_t(sender)].quad.state().position;
    std::vector<uint8_t> bytes(static_cast<const uint8_t*>(buffer->data),
                               static_cast<const uint8_t*>(buffer->data) + buffer->data_size);
    for (std::size_t j = 0; j < drones.size(); ++j) {
      if (int(j) == sender) continue;
      if (auto when = comm.delivery_utime(now, from, camera_pose(drones[j]), world)) {
        in_flight.emplace(*when, std::make_pair(int(j), bytes));
      }
    }
  }

  Eigen::Isometry3d body_pose(const Drone& d) const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() = d.quad.state().attitude.toRotationMatrix();
    t.translation() = d.quad.state().position;
    return t;
  }

  Eigen::Isometry3d camera_pose(const Drone& d) const { return body_pose(d) * body_to_camera; }

  // The camera pose as the drone itself believes it: the truth shifted by its odometry's drift.
  pose_t estimated_camera_pose(const Drone& d) const {
    Eigen::Isometry3d t = camera_pose(d);
    t.translation() += d.odometry.bias();
    return to_pose(t);
  }

  std::vector<DroneBody> others(std::size_t self) const {
    std::vector<DroneBody> bodies;
    for (std::size_t j = 0; j < drones.size(); ++j) {
      if (j != self) bodies.push_back({drones[j].spec.id, body_pose(drones[j]), scenario.vehicle.radius_m});
    }
    return bodies;
  }

  std::size_t index_of(const Drone& d) const { return std::size_t(&d - drones.data()); }

  // Whether fault K strikes D's message on CHANNEL: one draw per fault and message, so that no
  // fault's draws depend on another's; counted in the fault's state.
  bool strikes(std::size_t k, const Drone& d, const std::string& channel) {
    const FaultSpec& f = scenario.faults[k];
    if (!f.per_message() || f.target != channel || !f.applies_to(d.spec.id)) return false;
    ++faults[k].messages;
    const bool hit = std::uniform_real_distribution<double>(0, 1)(fault_rngs[index_of(d)]) < f.share;
    faults[k].struck += hit;
    return hit;
  }

  // Whether timed fault F acts on D's CHANNEL and has begun.
  bool under_way(const FaultSpec& f, const Drone& d, const std::string& channel) const {
    return f.target == channel && f.applies_to(d.spec.id) && now >= seconds_to_utime(f.at_s);
  }

  // Whether fault K, of KIND and for a count of messages (clock_jump, nan), strikes D's message
  // on CHANNEL now: under way and messages left, one of which it takes.
  bool takes_one(std::size_t k, FaultSpec::Kind kind, const Drone& d, const std::string& channel) {
    const FaultSpec& f = scenario.faults[k];
    int& left = faults[k].left[index_of(d)];
    if (f.kind != kind || !under_way(f, d, channel) || left == 0) return false;
    --left;
    return true;
  }

  // Whether D's message on CHANNEL reaches its bus: lost to each drop fault with its share, and to
  // a blackout while it lasts.
  bool delivered(const Drone& d, const std::string& channel) {
    bool lost = false;
    for (std::size_t k = 0; k < scenario.faults.size(); ++k) {
      const FaultSpec& f = scenario.faults[k];
      if (f.kind == FaultSpec::Kind::kDrop) lost |= strikes(k, d, channel);
      if (f.kind == FaultSpec::Kind::kBlackout && under_way(f, d, channel) &&
          now < seconds_to_utime(f.at_s + f.for_s)) {
        lost = true;
      }
    }
    return !lost;
  }

  // Whether the next of D's messages on CHANNEL carries a NaN (a nan fault is due).
  bool poisoned(const Drone& d, const std::string& channel) {
    bool poison = false;
    for (std::size_t k = 0; k < scenario.faults.size(); ++k) {
      poison |= takes_one(k, FaultSpec::Kind::kNan, d, channel);
    }
    return poison;
  }

  // Puts D's message MSG on CHANNEL onto its bus through the faults on the way: drop and
  // blackout (lost), clock jumps (stamp), nan (in the estimate or goal), then on the bytes
  // corrupt, reorder, delay and duplicate.
  template <class Msg>
  void send(Drone& d, const std::string& channel, Msg& msg) {
    if (!delivered(d, channel)) return;
    msg.utime = stamp(d, channel);
    if (poisoned(d, channel)) poison(msg);
    std::vector<uint8_t> bytes = encode_message(msg);
    const std::size_t i = index_of(d);
    bool delay = false, duplicate = false, hold = false;
    double delay_s = 0;
    for (std::size_t k = 0; k < scenario.faults.size(); ++k) {
      const FaultSpec& f = scenario.faults[k];
      if (f.kind == FaultSpec::Kind::kCorrupt && strikes(k, d, channel)) {
        for (int b = 0; b < f.bytes; ++b) {
          bytes[std::uniform_int_distribution<std::size_t>(0, bytes.size() - 1)(fault_rngs[i])] =
              uint8_t(std::uniform_int_distribution<int>(0, 255)(fault_rngs[i]));
        }
      }
      if (f.kind == FaultSpec::Kind::kReorder && strikes(k, d, channel)) hold = true;
      if (f.kind == FaultSpec::Kind::kDelay && strikes(k, d, channel)) {
        delay = true;
        delay_s = std::max(delay_s, f.delay_s);
      }
      if (f.kind == FaultSpec::Kind::kDuplicate && strikes(k, d, channel)) duplicate = true;
    }
    const auto held = held_back.find({i, channel});
    if (hold && held == held_back.end()) {
      held_back.emplace(std::make_pair(i, channel), std::move(bytes));
      return;
    }
    for (int copy = 0; copy < (duplicate ? 2 : 1); ++copy) {
      if (delay) {
        delayed.emplace(now + seconds_to_utime(delay_s), std::make_tuple(i, channel, bytes));
      } else {
        d.bus->publisher_of(channel).publish(channel, bytes.data(), unsigned(bytes.size()));
      }
    }
    if (held != held_back.end()) {  // the message held back goes after this one
      d.bus->publisher_of(channel).publish(channel, held->second.data(), unsigned(held->second.size()));
      held_back.erase(held);
    }
  }

  static void poison(odometry_t& msg) { msg.pose.position[0] = std::nan(""); }
  static void poison(mission_v3_t& msg) { msg.goal[0] = std::nan(""); }
  template <class Msg>
  static void poison(Msg&) {}  // nan faults are parsed for ODOMETRY and MISSION only

  // The messages delay faults held back that are due now.
  void release_delayed() {
    while (!delayed.empty() && delayed.begin()->first <= now) {
      const auto& [i, channel, bytes] = delayed.begin()->second;
      drones[i].bus->publisher_of(channel).publish(channel, bytes.data(), unsigned(bytes.size()));
      delayed.erase(delayed.begin());
    }
  }

  // The stamp of D's message on CHANNEL: now, shifted by each clock jump that is due.
  int64_t stamp(const Drone& d, const std::string& channel) {
    int64_t utime = now;
    for (std::size_t k = 0; k < scenario.faults.size(); ++k) {
      if (takes_one(k, FaultSpec::Kind::kClockJump, d, channel)) {
        utime += seconds_to_utime(scenario.faults[k].offset_s);
      }
    }
    return utime;
  }

  // Module M of D's stack built anew, with the scenario's latency and parameters, for CAUSE.
  void remake(Drone& d, std::size_t m, const std::string& cause) {
    d.modules[m] = host_stack_module((*stack)[m], *d.bus, d.spec.id, scenario.latency_s,
                                     scenario.module_params, &problems);
    note_restart(d, (*stack)[m].name, cause);
  }

  // What a module's process would do for it in live mode: a module whose inputs' clock was
  // reset is made afresh (module_main); and the kill faults due now: a module destroyed (it hears
  // and says nothing), and made afresh for_s later, as a crash and its respawn under procman.
  void supervise_modules() {
    for (Drone& d : drones) {
      for (std::size_t m = 0; m < stack->size() && m < d.modules.size(); ++m) {
        if (!d.modules[m] || !d.modules[m]->clock_reset_requested()) continue;
        spdlog::warn("sim: drone {}: {}: the inputs' clock was reset: the module starts afresh",
                     d.spec.id, (*stack)[m].name);
        d.modules[m].reset();
        remake(d, m, "the inputs' clock was reset");
      }
    }
    for (std::size_t k = 0; k < scenario.faults.size(); ++k) {
      const FaultSpec& f = scenario.faults[k];
      if (f.kind != FaultSpec::Kind::kKill) continue;
      const std::size_t m = faults[k].module;
      for (std::size_t i = 0; i < drones.size(); ++i) {
        Drone& d = drones[i];
        FaultState& state = faults[k];
        if (!f.applies_to(d.spec.id) || m >= d.modules.size()) continue;
        if (std::isnan(state.killed_at_s[i]) && now >= seconds_to_utime(f.at_s)) {
          d.modules[m].reset();
          state.killed_at_s[i] = utime_to_seconds(now);
          spdlog::warn("sim: fault: drone {}: {} killed at {:.2f} s", d.spec.id, f.target,
                       state.killed_at_s[i]);
        } else if (!std::isnan(state.killed_at_s[i]) && std::isnan(state.respawned_at_s[i]) &&
                   f.for_s > 0 && now >= seconds_to_utime(f.at_s + f.for_s)) {
          remake(d, m, "respawned after a kill fault");
          state.respawned_at_s[i] = utime_to_seconds(now);
          spdlog::warn("sim: fault: drone {}: {} made afresh at {:.2f} s", d.spec.id, f.target,
                       state.respawned_at_s[i]);
        }
      }
    }
  }

  nlohmann::json faults_json() const {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t k = 0; k < scenario.faults.size(); ++k) {
      const FaultSpec& f = scenario.faults[k];
      nlohmann::json j = {{"kind", f.kind_name()}, {"target", f.target}, {"drones", f.drones}};
      if (f.per_message()) {
        j["share"] = f.share;
        j["messages"] = faults[k].messages;
        j[f.kind == FaultSpec::Kind::kDrop ? "dropped" : "struck"] = faults[k].struck;
      } else {
        j["at_s"] = f.at_s;
      }
      if (f.kind == FaultSpec::Kind::kClockJump) j["offset_s"] = f.offset_s;
      if (f.kind == FaultSpec::Kind::kClockJump || f.kind == FaultSpec::Kind::kNan) {
        j["messages"] = f.messages;
      }
      if (f.kind == FaultSpec::Kind::kBlackout) j["for_s"] = f.for_s;
      if (f.kind == FaultSpec::Kind::kDelay) j["by_s"] = f.delay_s;
      if (f.kind == FaultSpec::Kind::kCorrupt) j["bytes"] = f.bytes;
      if (f.kind == FaultSpec::Kind::kKill) {
        j["for_s"] = f.for_s;
        nlohmann::json events = nlohmann::json::array();
        for (std::size_t i = 0; i < drones.size(); ++i) {
          if (std::isnan(faults[k].killed_at_s[i])) continue;
          nlohmann::json e = {{"drone", drones[i].spec.id}, {"killed_at_s", faults[k].killed_at_s[i]}};
          e["respawned_at_s"] = std::isnan(faults[k].respawned_at_s[i])
                                    ? nlohmann::json(nullptr)
                                    : nlohmann::json(faults[k].respawned_at_s[i]);
          events.push_back(e);
        }
        j["events"] = events;
      }
      out.push_back(j);
    }
    return out;
  }

  void publish_odometry(Drone& d) {
    const double dt = utime_to_seconds(now - d.last_odometry_utime);
    d.last_odometry_utime = now;
    odometry_t odom = d.odometry.measure(d.quad.state(), now, dt);
    if (!d.mavlink) {
      send(d, channels::kOdometry, odom);
      return;
    }
    // The vehicle's estimate goes to its bridge as MAVLink, which puts it on the bus.
    MavlinkSide& m = *d.mavlink;
    const Eigen::Isometry3d pose = to_isometry(odom.pose);
    const TestVehicleEstimate e{odom.utime, pose.translation(),
                                Eigen::Vector3d(odom.velocity[0], odom.velocity[1], odom.velocity[2]),
                                Eigen::Quaterniond(pose.linear()),
                                Eigen::Vector3d(odom.angular_velocity[0], odom.angular_velocity[1],
                                                odom.angular_velocity[2])};
    std::vector<mavlink::Message> out = m.vehicle.telemetry(now);
    out.push_back(m.vehicle.odometry(e));
    for (const auto& msg : out) m.vehicle_end->send(m.encoder.encode(msg));
  }

  // Moves the bytes between D's bridge (hosted, or a process over UDP) and its test vehicle;
  // whether any moved.
  bool pump_mavlink(Drone& d) {
    if (!d.mavlink) return false;
    MavlinkSide& m = *d.mavlink;
    bool moved = m.bridge && m.bridge->poll_link();
    const std::vector<uint8_t> bytes = m.vehicle_end->receive();
    if (bytes.empty()) return moved;
    std::vector<mavlink::Message> replies;
    for (const auto& r : m.parser.feed(bytes.data(), bytes.size())) m.vehicle.receive(now, r.message, replies);
    for (const auto& r : replies) m.vehicle_end->send(m.encoder.encode(r));
    for (const std::string& e : m.vehicle.take_events()) {
      spdlog::info("sim: drone {}: test vehicle: {}", d.spec.id, e);
    }
    return true;
  }

  // Renders every drone's frame on all cores (the renderer is stateless and each drone has its
  // own noise stream, so the frames do not depend on the thread count), then publishes them in
  // drone order.
  template <class Frame, class Render>
  std::vector<Frame> render_all(Render render) {
    std::vector<Frame> frames(drones.size());
    pool->run(drones.size(), [&](std::size_t i) { frames[i] = render(i); });
    return frames;
  }

  void publish_depth() {
    auto frames = render_all<DepthFrame>([this](std::size_t i) {
      return renderer.render_depth(world, others(i), camera_pose(drones[i]), drones[i].camera_rng);
    });
    for (std::size_t i = 0; i < drones.size(); ++i) {
      Drone& d = drones[i];
      d.observed.observe(world, camera_pose(d), depth_intrinsics, scenario.camera.depth.max_range_m);
      depth_image_t msg{};
      msg.intrinsics = to_message(depth_intrinsics);
      msg.camera_pose = estimated_camera_pose(d);
      msg.min_range_m = float(scenario.camera.depth.min_range_m);
      msg.max_range_m = float(scenario.camera.depth.max_range_m);
      set_array(msg.depth_m, msg.num_pixels, std::move(frames[i].depth_m));
      send(d, channels::kDepth, msg);
    }
  }

  void publish_rgb() {
    auto frames = render_all<RgbFrame>([this](std::size_t i) {
      return renderer.render_rgb(world, others(i), camera_pose(drones[i]), appearance,
                                 rgb_intrinsics.width, rgb_intrinsics.height);
    });
    for (std::size_t i = 0; i < drones.size(); ++i) {
      rgb_image_t msg{};
      msg.intrinsics = to_message(rgb_intrinsics);
      msg.camera_pose = estimated_camera_pose(drones[i]);
      msg.encoding = rgb_image_t::ENCODING_RGB8;
      set_array(msg.data, msg.num_bytes, std::move(frames[i].rgb));
      send(drones[i], channels::kRgb, msg);
    }
  }

  void publish_missions() {
    for (Drone& d : drones) {
      mission_v3_t m{};
      for (int k = 0; k < 3; ++k) m.goal[k] = d.spec.goal[k];
      m.goal_tolerance_m = scenario.goal_tolerance_m;
      m.max_velocity_mps = d.spec.max_vel_mps;
      m.max_acceleration_mps2 = scenario.vehicle.max_acc_mps2;
      m.max_yaw_rate_rad_s = scenario.vehicle.max_yaw_rate_rad_s;
      m.swarm_clearance_m = scenario.vehicle.swarm_clearance_m;
      // The operator's geofence: the world's bounds, which the metrics count leaving as a collision.
      m.has_geofence = true;
      for (int k = 0; k < 3; ++k) {
        m.geofence_min[k] = scenario.bounds.min[k];
        m.geofence_max[k] = scenario.bounds.max[k];
      }
      send(d, channels::kMission, m);
    }
  }

  void publish_truth(const RunMetrics& metrics) {
    world_truth_t truth{};
    truth.utime = now;
    std::vector<drone_truth_t> states;
    for (std::size_t i = 0; i < drones.size(); ++i) {
      const Drone& d = drones[i];
      drone_truth_t s{};
      s.id = d.spec.id;
      s.pose = to_pose(body_pose(d));
      for (int k = 0; k < 3; ++k) {
        s.velocity[k] = d.quad.state().velocity[k];
        s.angular_velocity[k] = d.quad.state().angular_velocity_body[k];
      }
      s.collided = metrics.drones()[i].collided;
      s.reached_goal = metrics.drones()[i].reached_goal;
      states.push_back(s);
    }
    set_array(truth.drones, truth.num_drones, states);
    world_bus->lcm().publish(channels::kWorldTruth, &truth);
  }

  void publish_obstacles() {
    world_obstacles_t msg{};
    msg.utime = now;
    for (int k = 0; k < 3; ++k) {
      msg.bounds_min[k] = scenario.bounds.min[k];
      msg.bounds_max[k] = scenario.bounds.max[k];
    }
    std::vector<obstacle_t> obstacles;
    for (const Prism& p : scenario.obstacles) obstacles.push_back(to_message(p));
    set_array(msg.obstacles, msg.num_obstacles, obstacles);
    world_bus->lcm().publish(channels::kWorldObstacles, &msg);
  }

  void deliver_comm() {
    while (!in_flight.empty() && in_flight.begin()->first <= now) {
      const auto& [drone, bytes] = in_flight.begin()->second;
      drones[std::size_t(drone)].bus->lcm().publish(channels::kSwarmTrajectoryIn, bytes.data(),
                                                    unsigned(bytes.size()));
      in_flight.erase(in_flight.begin());
    }
  }

  // Lets every module answer what was published, until every bus is quiet. No module hears another
  // drone's bus, so the drones settle apart, in parallel; what they said is heard after.
  void settle_buses() {
    world_bus->drain();  // only this process publishes there
    const std::vector<std::size_t> working = drones_with_work();
    pool->run(working.size(), [&](std::size_t k) {
      Drone& d = drones[working[k]];
      for (d.settle_round = 0;; ++d.settle_round) {
        bool busy = d.bus->release_due(now) > 0;
        busy |= d.bus->drain() > 0;
        busy |= pump_mavlink(d);
        if (!busy) break;
      }
    });
    hear_all();
  }

  // The drones whose bus may have something to handle now, in drone order. Batch mode: those with
  // a message queued (memq's notify pipe is readable exactly while its queue holds one), a
  // deferred message due or a MAVLink link to pump; most steps have none, and waking the pool for
  // them would cost more than the step. Live mode: all.
  std::vector<std::size_t> drones_with_work() {
    std::vector<std::size_t> working;
    std::vector<pollfd> queued(drones.size());
    for (std::size_t i = 0; i < drones.size(); ++i) queued[i] = {drones[i].bus->lcm().getFileno(), POLLIN, 0};
    const bool polled = !options.realtime && poll(queued.data(), queued.size(), 0) >= 0;
    for (std::size_t i = 0; i < drones.size(); ++i) {
      const Drone& d = drones[i];
      if (!polled || (queued[i].revents & POLLIN) || d.bus->has_due(now) || d.mavlink) working.push_back(i);
    }
    return working;
  }

  void step_physics(int64_t dt_us) {
    const double dt = utime_to_seconds(dt_us);
    for (Drone& d : drones) {
      if (d.crashed) continue;
      const QuadrotorState& state = d.quad.state();
      if (d.mavlink) {
        MavlinkTestVehicle& v = d.mavlink->vehicle;
        const Setpoint sp = v.command(now, state.position, yaw_of(state.attitude), state.velocity.z());
        if (!v.resting()) d.quad.step(dt, controller.compute(state, sp));  // disarmed on the ground: still
        d.quad.stand_on(v.ground_z());
        continue;
      }
      const bool was_holding = d.link.holding();
      const Setpoint& sp = d.link.command(now, state.position, yaw_of(state.attitude));
      if (d.link.holding() && !was_holding) {
        problems.add("sim", "a vehicle holds: no setpoint");
        spdlog::warn("sim: drone {}: no setpoint for {:.2f} s: the vehicle holds where it is",
                     d.spec.id, utime_to_seconds(now - d.link.stamp_utime()));
      }
      d.quad.step(dt, controller.compute(state, sp));
    }
  }

  std::vector<Eigen::Vector3d> positions() const {
    std::vector<Eigen::Vector3d> p;
    for (const Drone& d : drones) p.push_back(d.quad.state().position);
    return p;
  }

  nlohmann::json run() {
    open();
    RunMetrics metrics(scenario, world);
    const int64_t dt_us = std::max<int64_t>(1, std::llround(1e6 / scenario.physics_hz));
    const int64_t end_us = seconds_to_utime(scenario.duration_s);
    Schedule odometry(scenario.odometry.rate_hz), depth(scenario.camera.depth_rate_hz),
        rgb(scenario.camera.rgb_rate_hz), mission(1.0), truth(50.0), obstacles(1.0),
        progress(1.0);
    const auto wall_start = std::chrono::steady_clock::now();
    metrics.update(0.0, positions());

    for (now = 0; now < end_us && !metrics.all_done(); now += dt_us) {
      if (options.realtime) pace(wall_start);
      supervise_modules();
      if (obstacles.due(now)) publish_obstacles();
      if (mission.due(now)) publish_missions();
      if (odometry.due(now)) {
        for (Drone& d : drones) publish_odometry(d);
      }
      if (depth.due(now)) {
        publish_depth();
      }
      if (rgb.due(now)) {
        publish_rgb();
      }
      if (truth.due(now)) publish_truth(metrics);
      deliver_comm();
      release_delayed();
      settle_buses();
      if (progress.due(now) && options.progress) {
        RunProgress p{utime_to_seconds(now), 0, int(drones.size())};
        for (const auto& d : metrics.drones()) p.drones_arrived += d.reached_goal;
        options.progress(p);
      }

      step_physics(dt_us);
      for (const CollisionEvent& c : metrics.update(utime_to_seconds(now + dt_us), positions())) {
        for (int id : c.ids) {
          for (Drone& d : drones) d.crashed |= d.spec.id == id;
        }
      }
    }
    for (std::size_t i = 0; i < drones.size(); ++i) {
      metrics.drones()[i].observed_area_m2 = drones[i].observed.area_m2();
    }
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
    const double sim_s = utime_to_seconds(now);
    nlohmann::json result = metrics.to_json(sim_s);
    if (!scenario.faults.empty()) result["faults"] = faults_json();
    result["restarts"] = restarts;
    result["problems"] = problems_json();
    result["wall_time_s"] = wall_s;
    result["real_time_factor"] = wall_s > 0 ? sim_s / wall_s : 0.0;
    result["mode"] = options.realtime ? "live" : "batch";
    result["params"] = "params.yaml";
    // The log closed first: a result.json present says the run, its log included, is complete.
    log.reset();
    write_file_atomically(options.out_dir + "/result.json", result.dump(2) + "\n");
    return result;
  }

  // The hosted modules' problems, most frequent first (batch mode; live, each process logs its own).
  nlohmann::json problems_json() const {
    const std::map<ProblemTally::Key, int64_t> counts = problems.counts();
    std::vector<std::pair<ProblemTally::Key, int64_t>> rows(counts.begin(), counts.end());
    std::stable_sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [key, count] : rows) out.push_back({{"module", key.first}, {"kind", key.second}, {"count", count}});
    return out;
  }

  // Live mode: keeps simulated time from running ahead of the wall clock, serving the buses
  // while it waits.
  void pace(std::chrono::steady_clock::time_point wall_start) {
    const auto due = wall_start + std::chrono::microseconds(now);
    while (std::chrono::steady_clock::now() < due) {
      bool any = false;
      for (Drone& d : drones) {
        any |= pump_mavlink(d);
        any |= d.bus->handle_one(0);
      }
      hear_all();
      if (!any) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
};

Simulator::Simulator(Scenario scenario, RunOptions options)
    : impl_(std::make_unique<Impl>(std::move(scenario), std::move(options))) {}

Simulator::~Simulator() = default;

nlohmann::json Simulator::run() { return impl_->run(); }

}  // namespace mpcde::sim
