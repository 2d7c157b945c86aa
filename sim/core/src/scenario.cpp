#include "mpcde/sim/scenario.hpp"

#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/sim/drone_stack.hpp"
#include "mpcde/sim/forest.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

namespace mpcde::sim {
namespace {

Eigen::Vector3d vec3(const ConfigNode& node, const std::string& key) {
  const auto v = node.get<std::vector<double>>(key);
  if (v.size() != 3) node.fail_key(key, "expected a list of 3 numbers [x, y, z]");
  return {v[0], v[1], v[2]};
}

Eigen::Vector2d vec2(const ConfigNode& node, const std::string& key) {
  const auto v = node.get<std::vector<double>>(key);
  if (v.size() != 2) node.fail_key(key, "expected a list of 2 numbers [x, y]");
  return {v[0], v[1]};
}

double positive(const ConfigNode& node, const std::string& key, double fallback) {
  const double v = node.get_or<double>(key, fallback);
  if (!(v > 0) || !std::isfinite(v)) node.fail_key(key, "must be a positive number");
  return v;
}

// A limit that goes into every MISSION: within the range every module's mission check accepts
// (a mission outside it is refused by all of them, and the drone would not fly).
double mission_limit(const ConfigNode& node, const std::string& key, double fallback, double max) {
  const double v = node.get_or<double>(key, fallback);
  if (!(v >= kMinPlausibleLimit && v <= max)) {
    std::ostringstream range;
    range << "must be within [" << kMinPlausibleLimit << ", " << max << "] (what a MISSION may carry)";
    node.fail_key(key, range.str());
  }
  return v;
}

double non_negative(const ConfigNode& node, const std::string& key, double fallback) {
  const double v = node.get_or<double>(key, fallback);
  if (!(v >= 0) || !std::isfinite(v)) node.fail_key(key, "must be zero or positive");
  return v;
}

std::string text_of(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return out.str();
}

Prism parse_obstacle(const ConfigNode& node, const Bounds& bounds) {
  const std::string type = node.get<std::string>("type");
  const double z_min = node.get_or<double>("z_min", bounds.min.z());
  const double z_max = node.get_or<double>("z_max", bounds.max.z());
  if (!(z_max > z_min)) node.fail_key("z_max", "must be above z_min");
  Prism prism;
  try {
    if (type == "cylinder") {
      prism = make_cylinder(vec2(node, "center"), positive(node, "radius", 0), z_min, z_max);
    } else if (type == "box") {
      const Eigen::Vector2d size = vec2(node, "size");
      if (!(size.minCoeff() > 0)) node.fail_key("size", "both sides must be positive");
      prism = make_box(vec2(node, "center"), size, node.get_or<double>("yaw", 0.0), z_min, z_max);
    } else if (type == "polygon") {
      std::vector<Eigen::Vector2d> vertices;
      for (const ConfigNode& v : node.list("vertices")) {
        const auto xy = v.as<std::vector<double>>();
        if (xy.size() != 2) v.fail("expected a vertex [x, y]");
        vertices.emplace_back(xy[0], xy[1]);
      }
      prism = make_polygon(vertices, z_min, z_max);
    } else {
      node.fail_key("type", "'" + type + "' is not one of: cylinder, box, polygon");
    }
  } catch (const std::invalid_argument& e) {
    node.fail(e.what());
  }
  node.finish();
  return prism;
}

ForestConfig parse_forest(const ConfigNode& node, const Bounds& bounds) {
  ForestConfig forest;
  if (node.has("preset")) {
    const std::string preset = node.get<std::string>("preset");
    try {
      forest.spec = forest_preset(preset);
    } catch (const std::invalid_argument&) {
      node.fail_key("preset", "'" + preset + "' is not one of: sparse, medium, dense");
    }
  }
  ForestSpec& spec = forest.spec;
  spec.count = node.get_or<int>("count", spec.count);
  if (spec.count < 0) node.fail_key("count", "must be zero or positive");
  spec.density_per_m2 = non_negative(node, "density", spec.density_per_m2);
  if (node.has("radius")) {
    const auto r = node.get<std::vector<double>>("radius");
    if (r.size() != 2 || !(r[0] > 0) || r[1] < r[0]) {
      node.fail_key("radius", "expected [min, max] with 0 < min <= max");
    }
    spec.radius_min = r[0];
    spec.radius_max = r[1];
  }
  spec.min_gap = non_negative(node, "min_gap", spec.min_gap);
  spec.z_min = bounds.min.z();
  spec.z_max = node.get_or<double>("height", bounds.max.z());
  if (auto region = node.optional_child("region")) {
    spec.region_min = vec2(*region, "min");
    spec.region_max = vec2(*region, "max");
    if (!(spec.region_max.array() > spec.region_min.array()).all()) {
      region->fail("max must be above min on both axes");
    }
    region->finish();
  } else {
    spec.region_min = bounds.min.head<2>();
    spec.region_max = bounds.max.head<2>();
  }
  forest.keep_out_m = non_negative(node, "keep_out_m", forest.keep_out_m);
  node.touch("clear");
  if (node.has("clear")) {
    for (const ConfigNode& box : node.list("clear")) {
      const Eigen::Vector2d lo = vec2(box, "min"), hi = vec2(box, "max");
      if (!(hi.array() > lo.array()).all()) box.fail("max must be above min on both axes");
      box.finish();
      spec.clear_boxes.emplace_back(lo, hi);
    }
  }
  if (spec.count == 0 && spec.density_per_m2 == 0) {
    node.fail("give count, density or preset");
  }
  node.finish();
  return forest;
}

bool inside(const Bounds& b, const Eigen::Vector3d& p) {
  return (p.array() >= b.min.array()).all() && (p.array() <= b.max.array()).all();
}

}  // namespace

const char* comm_model_name(CommModel model) {
  switch (model) {
    case CommModel::kDenied: return "denied";
    case CommModel::kFov: return "fov";
    case CommModel::kDelayed: return "delayed";
    case CommModel::kIdeal: return "ideal";
  }
  return "?";
}

namespace {

// The module MODULE of S's pilot; else fails KEY of NODE, naming the pilot's modules.
const StackModule& pilot_module(const Scenario& s, const ConfigNode& node, const std::string& key,
                                const std::string& module) {
  const auto& stack = drone_stack(s.pilot);
  for (const StackModule& m : stack) {
    if (m.name == module) return m;
  }
  std::string names;
  for (const StackModule& m : stack) names += (names.empty() ? "" : ", ") + m.name;
  node.fail_key(key, "no module '" + module + "' in pilot " + s.pilot + " (" + names + ")");
}

// One entry of `faults:`: {drop: CHANNEL, share: P}, {kill: MODULE, at_s: T, for_s: D} or
// {clock_jump: CHANNEL, at_s: T, offset_s: S, messages: N}, each with optional drones: [ids].
FaultSpec parse_fault(const ConfigNode& node, const Scenario& s) {
  using K = FaultSpec::Kind;
  static const std::set<std::string> kSimChannels = {channels::kDepth, channels::kRgb,
                                                     channels::kOdometry, channels::kMission};
  static const std::pair<const char*, K> kKinds[] = {
      {"drop", K::kDrop},           {"kill", K::kKill},       {"clock_jump", K::kClockJump},
      {"blackout", K::kBlackout},   {"delay", K::kDelay},     {"duplicate", K::kDuplicate},
      {"reorder", K::kReorder},     {"corrupt", K::kCorrupt}, {"nan", K::kNan}};
  FaultSpec f;
  int kinds = 0;
  for (const auto& [key, kind] : kKinds) {
    if (!node.has(key)) continue;
    ++kinds;
    f.kind = kind;
    f.target = node.get<std::string>(key);
    if (kind == K::kKill) {
      pilot_module(s, node, key, f.target);
    } else if (kind == K::kNan && f.target != channels::kOdometry && f.target != channels::kMission) {
      node.fail_key(key, "'" + f.target + "': NaNs go into ODOMETRY or MISSION");
    } else if (!kSimChannels.count(f.target)) {
      node.fail_key(key, "'" + f.target + "' is not a channel the simulator publishes to a drone "
                         "(DEPTH, RGB, ODOMETRY, MISSION)");
    }
  }
  if (kinds != 1) {
    node.fail("a fault is one of drop, kill, clock_jump, blackout, delay, duplicate, reorder, "
              "corrupt or nan");
  }
  f.drones = node.get_or<std::vector<int>>("drones", {});
  for (int id : f.drones) {
    const bool known = std::any_of(s.drones.begin(), s.drones.end(),
                                   [id](const DroneSpec& d) { return d.id == id; });
    if (!known) node.fail_key("drones", "no drone " + std::to_string(id) + " in the scenario");
  }
  // A drone behind the PX4 bridge gets its ODOMETRY from the bridge, never from the simulator.
  if (f.kind != K::kKill && f.target == channels::kOdometry) {
    for (const DroneSpec& d : s.drones) {
      if (d.via_mavlink() && f.applies_to(d.id)) {
        node.fail("drone " + std::to_string(d.id) + " flies through the PX4 bridge (bridge: mavlink): its ODOMETRY "
                  "comes from its bridge, and a fault on it would not be injected");
      }
    }
  }
  if (f.per_message()) {
    // A drop must say how often; the others strike every message unless told otherwise.
    f.share = f.kind == K::kDrop ? non_negative(node, "share", 0) : node.get_or<double>("share", 1.0);
    if (!(f.share >= 0 && f.share <= 1)) node.fail_key("share", "must be in [0, 1]");
  } else {
    f.at_s = non_negative(node, "at_s", 0);
  }
  switch (f.kind) {
    case K::kKill:
      f.for_s = non_negative(node, "for_s", 0);
      break;
    case K::kBlackout:
      f.for_s = node.get<double>("for_s");
      if (!(f.for_s > 0) || !std::isfinite(f.for_s)) node.fail_key("for_s", "must be positive");
      break;
    case K::kClockJump:
      f.offset_s = node.get<double>("offset_s");
      if (!std::isfinite(f.offset_s)) node.fail_key("offset_s", "must be finite");
      [[fallthrough]];
    case K::kNan:
      f.messages = node.get_or<int>("messages", 1);
      if (f.messages < 1) node.fail_key("messages", "must be at least 1");
      break;
    case K::kDelay:
      f.delay_s = node.get<double>("by_s");
      if (!(f.delay_s > 0) || !std::isfinite(f.delay_s)) node.fail_key("by_s", "must be positive");
      break;
    case K::kCorrupt:
      f.bytes = node.get_or<int>("bytes", f.bytes);
      if (f.bytes < 1) node.fail_key("bytes", "must be at least 1");
      break;
    case K::kDrop:
    case K::kDuplicate:
    case K::kReorder:
      break;
  }
  node.finish();
  return f;
}


// world: bounds and obstacles into S; the random forest's node, placed once the drones are known.
std::optional<ConfigNode> parse_world(const ConfigNode& root, Scenario& s) {
  const ConfigNode world = root.child("world");
  {
    const ConfigNode b = world.child("bounds");
    s.bounds.min = vec3(b, "min");
    s.bounds.max = vec3(b, "max");
    if (!(s.bounds.max.array() > s.bounds.min.array()).all()) b.fail("max must exceed min on every axis");
    b.finish();
  }
  world.touch("obstacles");
  if (world.has("obstacles")) {
    for (const ConfigNode& o : world.list("obstacles")) s.obstacles.push_back(parse_obstacle(o, s.bounds));
  }
  auto forest_node = world.optional_child("random_forest");
  world.finish();
  return forest_node;
}

void parse_vehicle(const ConfigNode& v, VehicleSpec& vehicle) {
  vehicle.radius_m = positive(v, "radius", vehicle.radius_m);
  vehicle.max_vel_mps = mission_limit(v, "max_vel", vehicle.max_vel_mps, kMaxPlausibleSpeedMps);
  vehicle.max_acc_mps2 =
      mission_limit(v, "max_acc", vehicle.max_acc_mps2, kMaxPlausibleAccelerationMps2);
  vehicle.max_yaw_rate_rad_s =
      mission_limit(v, "max_yaw_rate", vehicle.max_yaw_rate_rad_s, kMaxPlausibleYawRateRadS);
  vehicle.swarm_clearance_m =
      mission_limit(v, "swarm_clearance", vehicle.swarm_clearance_m, kMaxPlausibleClearanceM);
  v.finish();
}

// NODE's bridge: key, DEFAULT without one; direct or mavlink.
std::string bridge_of(const ConfigNode& node, const std::string& fallback) {
  const std::string bridge = node.get_or<std::string>("bridge", fallback);
  if (bridge != "direct" && bridge != "mavlink") node.fail_key("bridge", "'" + bridge + "' is neither direct nor mavlink");
  return bridge;
}

// drones: into S; their nodes are returned, for errors found later (a start inside the forest).
std::vector<ConfigNode> parse_drones(const ConfigNode& root, Scenario& s) {
  std::vector<ConfigNode> drones = root.list("drones");
  if (drones.empty()) root.fail_key("drones", "at least one drone is needed");
  const std::string default_bridge = bridge_of(root, "direct");
  std::set<int> ids;
  for (const ConfigNode& d : drones) {
    DroneSpec drone;
    drone.id = d.get<int>("id");
    if (drone.id < 1 || drone.id > 250) d.fail_key("id", "must be in [1, 250]");
    if (!ids.insert(drone.id).second) d.fail_key("id", "duplicate drone id " + std::to_string(drone.id));
    drone.start = vec3(d, "start");
    drone.goal = vec3(d, "goal");
    drone.yaw = d.get_or<double>("yaw", 0.0);
    drone.max_vel_mps = mission_limit(d, "max_vel", s.vehicle.max_vel_mps, kMaxPlausibleSpeedMps);
    drone.bridge = bridge_of(d, default_bridge);
    if (!inside(s.bounds, drone.start)) d.fail_key("start", text_of(drone.start) + " is outside world.bounds");
    if (!inside(s.bounds, drone.goal)) d.fail_key("goal", text_of(drone.goal) + " is outside world.bounds");
    d.finish();
    s.drones.push_back(drone);
  }
  return drones;
}

void parse_camera(const ConfigNode& c, CameraConfig& camera) {
  CameraSpec& spec = camera.depth;
  spec.hfov_deg = positive(c, "hfov_deg", spec.hfov_deg);
  spec.vfov_deg = positive(c, "vfov_deg", spec.vfov_deg);
  if (spec.hfov_deg >= 170 || spec.vfov_deg >= 170) c.fail("fields of view must be under 170 degrees");
  spec.width = c.get_or<int>("width", spec.width);
  spec.height = c.get_or<int>("height", spec.height);
  if (spec.width < 8 || spec.height < 8 || spec.width > 1920 || spec.height > 1080) {
    c.fail("width and height must be within [8, 1920] x [8, 1080]");
  }
  spec.min_range_m = positive(c, "min_range", spec.min_range_m);
  spec.max_range_m = positive(c, "max_range", spec.max_range_m);
  if (spec.max_range_m <= spec.min_range_m) c.fail_key("max_range", "must exceed min_range");
  spec.depth_noise_per_m2 = non_negative(c, "depth_noise", spec.depth_noise_per_m2);
  spec.dropout_probability = non_negative(c, "dropout", spec.dropout_probability);
  if (spec.dropout_probability > 1) c.fail_key("dropout", "must be a probability in [0, 1]");
  camera.depth_rate_hz = positive(c, "rate_hz", camera.depth_rate_hz);
  camera.rgb_rate_hz = non_negative(c, "rgb_rate_hz", camera.rgb_rate_hz);
  camera.rgb_width = c.get_or<int>("rgb_width", camera.rgb_width);
  camera.rgb_height = c.get_or<int>("rgb_height", camera.rgb_height);
  if (camera.rgb_width < 8 || camera.rgb_height < 8) c.fail("rgb_width and rgb_height must be at least 8");
  c.finish();
}

void parse_odometry(const ConfigNode& o, OdometrySpec& odometry) {
  odometry.rate_hz = positive(o, "rate_hz", odometry.rate_hz);
  odometry.position_noise_m = non_negative(o, "position_noise_m", odometry.position_noise_m);
  odometry.velocity_noise_mps = non_negative(o, "velocity_noise_mps", odometry.velocity_noise_mps);
  odometry.drift_mps = non_negative(o, "drift_mps", odometry.drift_mps);
  o.finish();
}

void parse_comm(const ConfigNode& c, CommSpec& comm) {
  const std::string model = c.get_or<std::string>("model", "denied");
  if (model == "denied") comm.model = CommModel::kDenied;
  else if (model == "fov") comm.model = CommModel::kFov;
  else if (model == "delayed") comm.model = CommModel::kDelayed;
  else if (model == "ideal") comm.model = CommModel::kIdeal;
  else c.fail_key("model", "'" + model + "' is not one of: denied, fov, delayed, ideal");
  comm.delay_s = non_negative(c, "delay_s", comm.model == CommModel::kFov ? 0.0 : comm.delay_s);
  comm.range_m = positive(c, "range_m", comm.range_m);
  c.finish();
}

// latency_s and modules: per module of the scenario's pilot.
void parse_module_sections(const ConfigNode& root, Scenario& s) {
  if (auto l = root.optional_child("latency_s")) {
    for (const std::string& module : l->keys()) {
      pilot_module(s, *l, module, module);
      s.latency_s[module] = non_negative(*l, module, 0);
    }
    l->finish();
  }
  if (auto m = root.optional_child("modules")) {
    for (const std::string& module : m->keys()) {
      const ConfigNode params = m->child(module);
      if (module == kPx4BridgeModule && s.any_via_mavlink()) {
        px4_bridge_params(&params);  // errors name the scenario file and line
      } else {
        pilot_module(s, *m, module, module).check(params);
      }
      YAML::Emitter text;
      text << params.yaml();
      s.module_params[module] = text.c_str();
    }
    m->finish();
  }
}

// The random forest, kept clear of every drone's start and goal.
void place_forest(const ConfigNode& node, Scenario& s) {
  const ForestConfig forest = parse_forest(node, s.bounds);
  ForestSpec spec = forest.spec;
  for (const DroneSpec& d : s.drones) {
    spec.keep_out.emplace_back(d.start.head<2>(), forest.keep_out_m);
    spec.keep_out.emplace_back(d.goal.head<2>(), forest.keep_out_m);
  }
  const auto pillars = generate_forest(spec, s.seed, s.obstacles);
  s.forest_requested = spec.count > 0
                           ? spec.count
                           : int(std::lround(spec.density_per_m2 *
                                             (spec.region_max - spec.region_min).prod()));
  s.forest_placed = int(pillars.size());
  s.obstacles.insert(s.obstacles.end(), pillars.begin(), pillars.end());
}

// Drones must start and end clear of every obstacle.
void check_drones_clear(const Scenario& s, const std::vector<ConfigNode>& drones) {
  const World check(s.bounds, s.obstacles);
  for (std::size_t i = 0; i < s.drones.size(); ++i) {
    const ConfigNode& d = drones[i];
    for (const char* key : {"start", "goal"}) {
      const Eigen::Vector3d p = std::string(key) == "start" ? s.drones[i].start : s.drones[i].goal;
      const double clearance = check.obstacle_distance(p);
      if (clearance < s.vehicle.radius_m) {
        d.fail_key(key, text_of(p) + " is inside obstacle " +
                            std::to_string(check.nearest_obstacle(p)) + " (clearance " +
                            std::to_string(clearance) + " m < radius " +
                            std::to_string(s.vehicle.radius_m) + " m)");
      }
    }
  }
}

}  // namespace

bool Scenario::logs(const std::string& channel) const {
  const channels::ChannelSpec* spec = channels::find(channel);
  const bool map = channel == channels::kLocalMap;
  return !spec || spec->logged || (channels::image_channel(channel) && log_images) || (map && log_maps);
}

bool FaultSpec::applies_to(int drone_id) const {
  return drones.empty() || std::find(drones.begin(), drones.end(), drone_id) != drones.end();
}

const char* FaultSpec::kind_name() const {
  switch (kind) {
    case Kind::kDrop: return "drop";
    case Kind::kKill: return "kill";
    case Kind::kClockJump: return "clock_jump";
    case Kind::kBlackout: return "blackout";
    case Kind::kDelay: return "delay";
    case Kind::kDuplicate: return "duplicate";
    case Kind::kReorder: return "reorder";
    case Kind::kCorrupt: return "corrupt";
    case Kind::kNan: return "nan";
  }
  return "?";
}

bool FaultSpec::per_message() const {
  return kind == Kind::kDrop || kind == Kind::kDelay || kind == Kind::kDuplicate ||
         kind == Kind::kReorder || kind == Kind::kCorrupt;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source_name,
                        const std::vector<std::string>& overrides, std::optional<uint64_t> seed) {
  const ConfigNode root =
      ConfigNode::load_string_with_overrides(yaml_text, source_name, overrides, "--set");
  Scenario s;
  s.source = source_name;
  s.overrides = overrides;
  s.name = root.get<std::string>("name");
  const int64_t file_seed = root.get_or<int64_t>("seed", 1);
  if (file_seed < 0) root.fail_key("seed", "must be zero or positive");
  s.seed = seed ? *seed : uint64_t(file_seed);
  s.duration_s = positive(root, "duration_s", s.duration_s);
  s.goal_tolerance_m = positive(root, "goal_tolerance_m", s.goal_tolerance_m);
  s.physics_hz = positive(root, "physics_hz", s.physics_hz);
  s.pilot = root.get_or<std::string>("pilot", s.pilot);
  try {
    drone_stack(s.pilot);
  } catch (const std::invalid_argument& e) {
    root.fail_key("pilot", std::string(e.what()) + " (known: " + pilot_names() + ")");
  }

  const auto forest_node = parse_world(root, s);
  if (auto v = root.optional_child("vehicle")) parse_vehicle(*v, s.vehicle);
  const std::vector<ConfigNode> drones = parse_drones(root, s);
  if (auto c = root.optional_child("camera")) parse_camera(*c, s.camera);
  s.comm.range_m = s.camera.depth.max_range_m;
  if (auto o = root.optional_child("odometry")) parse_odometry(*o, s.odometry);
  if (auto c = root.optional_child("comm")) parse_comm(*c, s.comm);
  parse_module_sections(root, s);
  if (auto l = root.optional_child("log")) {
    s.log_images = l->get_or<bool>("images", false);
    s.log_maps = l->get_or<bool>("maps", false);
    l->finish();
  }
  if (root.has("faults")) {
    for (const ConfigNode& f : root.list("faults")) s.faults.push_back(parse_fault(f, s));
  }
  if (forest_node) place_forest(*forest_node, s);
  check_drones_clear(s, drones);
  root.finish();
  return s;
}

Scenario load_scenario(const std::string& path, const std::vector<std::string>& overrides,
                       std::optional<uint64_t> seed) {
  return parse_scenario(ConfigNode::read_file(path), path, overrides, seed);
}

}  // namespace mpcde::sim
