#include "mpcde/analysis/run_analysis.hpp"

#include "mpcde/logs/log_reader.hpp"
#include "mpcde/logs/truth_timeline.hpp"
#include "mpcde/runtime/config.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/runtime/params.hpp"
#include "mpcde/sim/observed_area.hpp"
#include "mpcde/sim/scenario.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/world_obstacles_t.hpp"
#include "mpcde/world_truth_t.hpp"
#include "mpcde/yaw_plan_t.hpp"
#include "mpcde/neighbour_prediction/neighbour_predictor.hpp"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>

namespace mpcde::analysis {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr int64_t kPathPeriodUs = 100000;  // paths.csv at 10 Hz

// ---- result.json --------------------------------------------------------------------------

struct RunResult {
  std::string path;
  std::string scenario_file;  // "" when result.json predates the key
  std::vector<std::string> overrides;
  uint64_t seed = 0;
  double sim_time_s = 0;
  bool success = false;
  std::map<int, double> observed_area_m2;  // by drone id
  json collisions;
};

// KEY of OBJECT as T; a missing key or a wrong type names the file and the key.
template <class T>
T required(const json& object, const std::string& key, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    throw AnalysisError(where + ": key '" + key + "' is missing");
  }
  try {
    return object.at(key).get<T>();
  } catch (const json::exception&) {
    throw AnalysisError(where + ": key '" + key + "' has the wrong type (" +
                        object.at(key).type_name() + ")");
  }
}

RunResult read_result(const fs::path& run_dir) {
  RunResult r;
  r.path = (run_dir / "result.json").string();
  std::ifstream in(r.path);
  if (!in) throw AnalysisError(r.path + ": cannot open (is " + run_dir.string() + " a run folder?)");
  json doc;
  try {
    doc = json::parse(in);
  } catch (const json::parse_error& e) {
    throw AnalysisError(r.path + ": not valid JSON: " + e.what());
  }
  if (doc.contains("scenario_file")) r.scenario_file = required<std::string>(doc, "scenario_file", r.path);
  if (doc.contains("overrides")) r.overrides = required<std::vector<std::string>>(doc, "overrides", r.path);
  r.seed = required<uint64_t>(doc, "seed", r.path);
  r.sim_time_s = required<double>(doc, "sim_time_s", r.path);
  r.success = required<bool>(doc, "success", r.path);
  for (const json& d : required<json>(doc, "drones", r.path)) {
    const std::string where = r.path + ": drones[]";
    r.observed_area_m2[required<int>(d, "id", where)] = required<double>(d, "observed_area_m2", where);
  }
  r.collisions = required<json>(doc, "collisions", r.path);
  for (const json& c : r.collisions) {
    const std::string where = r.path + ": collisions[]";
    required<double>(c, "time_s", where);
    required<std::string>(c, "kind", where);
    required<std::vector<int>>(c, "ids", where);
  }
  return r;
}

sim::Scenario rebuild_scenario(const RunResult& result, const std::string& scenario_override) {
  std::string file = scenario_override.empty() ? result.scenario_file : scenario_override;
  if (file.empty()) {
    throw AnalysisError(result.path + ": no scenario_file (written by an older mpcde): give --scenario FILE");
  }
  if (!fs::exists(file)) {
    throw AnalysisError(
        (scenario_override.empty() ? result.path + ": scenario_file '" : "--scenario '") + file +
        "' not found (relative paths are taken from the current folder, " + fs::current_path().string() +
        "): run where mpcde ran, or give --scenario FILE");
  }
  try {
    return sim::load_scenario(file, result.overrides, result.seed);
  } catch (const std::exception& e) {  // ConfigError names the file, line and key
    throw AnalysisError(std::string("rebuilding the run's scenario: ") + e.what());
  }
}

// ---- run.lcmlog ----------------------------------------------------------------------------

struct LoggedTracks {
  int64_t logged_utime;  // when it was on the bus
  track_list_t list;
};

struct LogData {
  std::vector<world_truth_t> truth;              // in log order
  logs::TruthTimeline timeline;                  // the same, interpolated
  std::optional<world_obstacles_t> obstacles;     // the first WORLD_OBSTACLES
  std::vector<std::pair<int, yaw_plan_t>> yaw_plans;  // (drone id, plan) in log order
  std::map<int, std::vector<LoggedTracks>> tracks;    // by drone id, in log order
  std::string damage;
};

// The drone id of a "D<id>/CHANNEL" event, if its channel is CHANNEL.
std::optional<int> drone_of(const std::string& event_channel, const std::string& channel) {
  const std::size_t slash = event_channel.find('/');
  if (slash < 2 || slash == std::string::npos || event_channel[0] != 'D' ||
      event_channel.compare(slash + 1, std::string::npos, channel) != 0) {
    return std::nullopt;
  }
  const std::string digits = event_channel.substr(1, slash - 1);
  if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; })) {
    return std::nullopt;
  }
  return std::stoi(digits);
}

LogData read_log(const std::string& path) {
  LogData log;
  logs::LogReader reader(path);  // throws, naming the file, if it cannot be opened
  std::string undecodable;
  // An event whose framing is sound but whose payload is not its type is damage too; the
  // first is reported and the reading goes on.
  auto decode = [&](auto& msg, const logs::LogEvent& e, const char* type) {
    if (msg.decode(e.data.data(), 0, int(e.data.size())) >= 0) return true;
    if (undecodable.empty()) {
      undecodable = path + ": event " + std::to_string(reader.events_read() - 1) + " (counting from 0) on " +
                    e.channel + " does not decode as " + type;
    }
    return false;
  };
  while (auto e = reader.next()) {
    if (e->channel == "WORLD/WORLD_TRUTH") {
      world_truth_t msg;
      if (!decode(msg, *e, "world_truth_t")) continue;
      log.timeline.add(msg);
      log.truth.push_back(std::move(msg));
    } else if (e->channel == "WORLD/WORLD_OBSTACLES") {
      world_obstacles_t msg;
      if (decode(msg, *e, "world_obstacles_t") && !log.obstacles) log.obstacles = std::move(msg);
    } else if (const auto id = drone_of(e->channel, "YAW_PLAN")) {
      yaw_plan_t msg;
      if (decode(msg, *e, "yaw_plan_t")) log.yaw_plans.emplace_back(*id, std::move(msg));
    } else if (const auto id = drone_of(e->channel, "TRACKS")) {
      track_list_t msg;
      if (decode(msg, *e, "track_list_t")) log.tracks[*id].push_back({e->utime, std::move(msg)});
    }
  }
  for (auto& [id, lists] : log.tracks) {
    std::stable_sort(lists.begin(), lists.end(), [](const LoggedTracks& a, const LoggedTracks& b) {
      return a.logged_utime < b.logged_utime;
    });
  }
  log.damage = reader.problem();
  if (!undecodable.empty()) log.damage += (log.damage.empty() ? "" : "; ") + undecodable;
  return log;
}

// The log must be the scenario's: the same drones and the same number of obstacles.
void check_matches(const sim::Scenario& scenario, const LogData& log, const std::string& log_path) {
  std::set<int> ids;
  for (const sim::DroneSpec& d : scenario.drones) ids.insert(d.id);
  for (const int id : log.timeline.ids()) {
    if (!ids.count(id)) {
      throw AnalysisError(log_path + ": drone " + std::to_string(id) + " is not in scenario '" +
                          scenario.source + "': is it this run's scenario?");
    }
  }
  if (log.obstacles && std::size_t(log.obstacles->num_obstacles) != scenario.obstacles.size()) {
    throw AnalysisError(log_path + ": the log's world has " + std::to_string(log.obstacles->num_obstacles) +
                        " obstacles, scenario '" + scenario.source + "' rebuilds " +
                        std::to_string(scenario.obstacles.size()) + ": is it this run's scenario?");
  }
}

// Drone ID's truth at UTIME; before the first or after the last sample (at 50 Hz, within 20 ms
// of the run's ends), that sample's.
std::optional<logs::DroneTruth> truth_near(const LogData& log, int id, int64_t utime) {
  if (log.timeline.empty()) return std::nullopt;
  return log.timeline.drone_at(id, std::clamp(utime, log.timeline.first_utime(), log.timeline.last_utime()));
}

// ---- tables --------------------------------------------------------------------------------

class Table {
 public:
  Table(const fs::path& path, const char* header, std::vector<std::string>& written)
      : path_(path.string()), file_(std::fopen(path_.c_str(), "w")) {
    if (!file_) throw AnalysisError(path_ + ": cannot write");
    std::fprintf(file_, "%s\n", header);
    written.push_back(path_);
  }
  ~Table() {
    if (file_) std::fclose(file_);
  }
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;

  __attribute__((format(printf, 2, 3))) void row(const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vfprintf(file_, format, args);
    va_end(args);
    std::fputc('\n', file_);
  }
  // A full disk shows only here.
  void close() {
    const bool failed = std::ferror(file_) != 0;
    if (std::fclose(file_) != 0 || failed) {
      file_ = nullptr;
      throw AnalysisError(path_ + ": write failed");
    }
    file_ = nullptr;
  }

 private:
  std::string path_;
  std::FILE* file_;
};

double seconds(int64_t utime) { return utime_to_seconds(utime); }

void write_paths(const LogData& log, const fs::path& out, std::vector<std::string>& written) {
  Table t(out / "paths.csv", "t_s,id,x_m,y_m,z_m,yaw_rad,speed_mps", written);
  int64_t next = 0;
  for (const world_truth_t& msg : log.truth) {
    if (msg.utime < next) continue;
    next = (msg.utime / kPathPeriodUs + 1) * kPathPeriodUs;
    for (const drone_truth_t& d : msg.drones) {
      const double speed = std::hypot(d.velocity[0], d.velocity[1], d.velocity[2]);
      t.row("%.3f,%d,%.4f,%.4f,%.4f,%.5f,%.4f", seconds(msg.utime), d.id, d.pose.position[0],
            d.pose.position[1], d.pose.position[2], yaw_of(d.pose), speed);
    }
  }
  t.close();
}

void write_nearest(const LogData& log, const fs::path& out, std::vector<std::string>& written) {
  Table t(out / "nearest.csv", "t_s,id,nearest_id,distance_m", written);
  for (const world_truth_t& msg : log.truth) {
    for (const drone_truth_t& a : msg.drones) {
      int nearest = -1;
      double best = INFINITY;
      for (const drone_truth_t& b : msg.drones) {
        if (b.id == a.id) continue;
        const double d = std::hypot(a.pose.position[0] - b.pose.position[0], a.pose.position[1] - b.pose.position[1],
                                    a.pose.position[2] - b.pose.position[2]);
        if (d < best) {
          best = d;
          nearest = b.id;
        }
      }
      if (nearest >= 0) t.row("%.3f,%d,%d,%.4f", seconds(msg.utime), a.id, nearest, best);
    }
  }
  t.close();
}

// The simulator keeps S_obs on ObservedArea's default grid (simulator.cpp).
double observed_cell_m(const sim::Scenario& scenario) { return sim::ObservedArea(scenario.bounds).cell_m(); }

// S_obs as the simulator computes it (simulator.cpp): the true camera pose at every depth frame,
// i.e. at the first physics step at or after k / camera.rate_hz, while the run went on.
std::vector<DroneObserved> write_observed(const sim::Scenario& scenario, const RunResult& result,
                                          const LogData& log, const fs::path& out,
                                          std::vector<std::string>& written) {
  const sim::World world(scenario.bounds, scenario.obstacles);
  const sim::Intrinsics intrinsics = sim::intrinsics_of(scenario.camera.depth);
  const Eigen::Isometry3d body_to_camera = sim::body_to_camera_optical();
  const double cell_m = observed_cell_m(scenario);
  const int64_t dt_us = std::max<int64_t>(1, std::llround(1e6 / scenario.physics_hz));
  const double rate_hz = scenario.camera.depth_rate_hz;

  Table cells(out / "observed.csv", "id,x_m,y_m,t_s", written);
  std::vector<DroneObserved> summary;
  for (const sim::DroneSpec& spec : scenario.drones) {
    DroneObserved d;
    d.id = spec.id;
    const auto given = result.observed_area_m2.find(spec.id);
    d.result_area_m2 = given == result.observed_area_m2.end() ? NAN : given->second;
    if (!log.timeline.empty()) {
      // A damaged log: no frames past the last truth read, rather than guessed ones.
      const int64_t end = log.damage.empty() ? seconds_to_utime(result.sim_time_s)
                                             : log.timeline.last_utime() + 1;
      sim::ObservedArea observed(scenario.bounds, cell_m);
      std::vector<Eigen::Vector2i> seen;
      int64_t frames = 0, next = 0;
      for (int64_t now = 0; now < end && rate_hz > 0; now += dt_us) {
        if (now < next) continue;
        next = std::llround(double(++frames) * 1e6 / rate_hz);
        seen.clear();
        const auto body = truth_near(log, spec.id, now);
        if (!body) continue;
        observed.observe(world, body->pose() * body_to_camera, intrinsics,
                         scenario.camera.depth.max_range_m, &seen);
        for (const Eigen::Vector2i& c : seen) {
          cells.row("%d,%.3f,%.3f,%.3f", spec.id, scenario.bounds.min.x() + cell_m * (c.x() + 0.5),
                    scenario.bounds.min.y() + cell_m * (c.y() + 0.5), seconds(now));
        }
        d.cells += int(seen.size());
      }
      d.area_m2 = observed.area_m2();
    }
    summary.push_back(d);
  }
  cells.close();

  Table t(out / "observed_area.csv", "id,cells,observed_area_m2,result_observed_area_m2", written);
  for (const DroneObserved& d : summary) t.row("%d,%d,%.2f,%.2f", d.id, d.cells, d.area_m2, d.result_area_m2);
  t.close();
  return summary;
}

void write_obstacles(const LogData& log, const fs::path& out, std::vector<std::string>& written) {
  Table t(out / "obstacles.csv", "index,shape,z_min_m,z_max_m,center_x_m,center_y_m,radius_m,vertices_xy_m", written);
  if (log.obstacles) {
    for (int i = 0; i < log.obstacles->num_obstacles; ++i) {
      const obstacle_t& o = log.obstacles->obstacles[std::size_t(i)];
      std::string vertices;  // "x y x y ...", counter-clockwise
      char xy[64];
      for (int k = 0; k < o.num_vertices; ++k) {
        std::snprintf(xy, sizeof xy, "%s%.4f %.4f", k ? " " : "", o.vertex_x[std::size_t(k)],
                      o.vertex_y[std::size_t(k)]);
        vertices += xy;
      }
      t.row("%d,%s,%.3f,%.3f,%.4f,%.4f,%.4f,%s", i, o.shape == obstacle_t::SHAPE_CYLINDER ? "cylinder" : "polygon",
            o.z_min, o.z_max, o.center[0], o.center[1], o.radius, vertices.c_str());
    }
  }
  t.close();
}

const char* mode_name(int8_t mode) {
  switch (mode) {
    case yaw_plan_t::MODE_TRACKING: return "tracking";
    case yaw_plan_t::MODE_EXPLORING: return "exploring";
    case yaw_plan_t::MODE_OBSERVING: return "observing";
    case yaw_plan_t::MODE_WATCHING: return "watching";
    default: return "unknown";
  }
}

void write_yaw_modes(const LogData& log, const fs::path& out, std::vector<std::string>& written) {
  Table t(out / "yaw_modes.csv", "t_s,id,mode,mode_name,safety_margin_s,safe_time_s,planned_yaw_rad", written);
  for (const auto& [id, plan] : log.yaw_plans) {
    t.row("%.3f,%d,%d,%s,%.3f,%.3f,%.5f", seconds(plan.utime), id, int(plan.mode), mode_name(plan.mode),
          plan.safety_margin_s, plan.safe_time_s, plan.yaw.empty() ? NAN : plan.yaw.front());
  }
  t.close();
}

// Where each collision happened: the mean true position of the drones involved.
void write_collisions(const RunResult& result, const LogData& log, const fs::path& out,
                      std::vector<std::string>& written) {
  Table t(out / "collisions.csv", "t_s,kind,ids,obstacle,x_m,y_m", written);
  for (const json& c : result.collisions) {
    const auto ids = c["ids"].get<std::vector<int>>();
    const int64_t utime = seconds_to_utime(c["time_s"].get<double>());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::string id_text;
    int found = 0;
    for (int id : ids) {
      id_text += (id_text.empty() ? "" : " ") + std::to_string(id);
      const auto body = truth_near(log, id, utime);
      if (!body) continue;
      sum += body->position;
      ++found;
    }
    const Eigen::Vector3d where = found ? Eigen::Vector3d(sum / found) : Eigen::Vector3d::Constant(NAN);
    t.row("%.3f,%s,%s,%d,%.4f,%.4f", seconds(utime), c["kind"].get<std::string>().c_str(), id_text.c_str(),
          c.value("obstacle", -1), where.x(), where.y());
  }
  t.close();
}

void write_facts(const sim::Scenario& scenario, const RunResult& result, const LogData& log,
                 const fs::path& out, std::vector<std::string>& written) {
  json facts;
  facts["scenario"] = scenario.name;
  facts["scenario_file"] = scenario.source;
  facts["seed"] = scenario.seed;
  facts["success"] = result.success;
  facts["sim_time_s"] = result.sim_time_s;
  facts["bounds"] = {{"min", {scenario.bounds.min.x(), scenario.bounds.min.y(), scenario.bounds.min.z()}},
                     {"max", {scenario.bounds.max.x(), scenario.bounds.max.y(), scenario.bounds.max.z()}}};
  facts["drone_radius_m"] = scenario.vehicle.radius_m;
  facts["collision_distance_m"] = 2 * scenario.vehicle.radius_m;
  facts["swarm_clearance_m"] = scenario.vehicle.swarm_clearance_m;  // every drone's MISSION
  facts["camera"] = {{"hfov_rad", scenario.camera.depth.hfov_deg * M_PI / 180},
                     {"max_range_m", scenario.camera.depth.max_range_m}};
  // observed.csv's grid: cell centres at min + cell_m * (i + 0.5), i < nx (x) or ny (y).
  const double cell_m = observed_cell_m(scenario);
  const Eigen::Vector2i grid = sim::ObservedArea(scenario.bounds, cell_m).cells();
  facts["observed_grid"] = {{"cell_m", cell_m}, {"nx", grid.x()}, {"ny", grid.y()}};
  facts["drones"] = json::array();
  for (const sim::DroneSpec& d : scenario.drones) {
    facts["drones"].push_back({{"id", d.id},
                               {"start", {d.start.x(), d.start.y(), d.start.z()}},
                               {"goal", {d.goal.x(), d.goal.y(), d.goal.z()}}});
  }
  facts["log_damage"] = log.damage;
  const std::string path = (out / "analysis.json").string();
  std::ofstream f(path);
  f << facts.dump(2) << "\n";
  if (!f) throw AnalysisError(path + ": cannot write");
  written.push_back(path);
}

// What LISTS, one drone's TRACKS, held at UTIME of the drone now at POSITION.
Sighting sighting(const std::vector<LoggedTracks>& lists, int64_t utime, const Eigen::Vector3d& position) {
  const auto after = std::upper_bound(lists.begin(), lists.end(), utime, [](int64_t t, const LoggedTracks& l) {
    return t < l.logged_utime;
  });
  Sighting best;
  if (after == lists.begin()) return best;
  const track_list_t& list = std::prev(after)->list;
  // In double: a garbled utime must not overflow.
  if (double(utime) - double(list.utime) > double(kTrackListMaxAgeUs)) return best;
  std::optional<neighbour_prediction::NeighbourPredictor> predictor;
  try {
    predictor.emplace(list);
  } catch (const std::invalid_argument&) {
    return best;  // a non-finite state: the planners refuse the whole list too
  }
  for (std::size_t i = 0; i < predictor->neighbours().size(); ++i) {
    const double error = (predictor->position_at(i, utime) - position).norm();
    if (!(error >= best.error_m)) best = {error, predictor->neighbours()[i].unseen};
  }
  return best;
}

std::vector<Encounter> find_encounters(const LogData& log) {
  static const std::vector<LoggedTracks> kNoLists;
  auto lists_of = [&](int id) -> const std::vector<LoggedTracks>& {
    const auto found = log.tracks.find(id);
    return found == log.tracks.end() ? kNoLists : found->second;
  };
  std::vector<Encounter> encounters;
  std::set<std::pair<int, int>> met;
  for (const world_truth_t& msg : log.truth) {
    for (const drone_truth_t& a : msg.drones) {
      for (const drone_truth_t& b : msg.drones) {
        if (a.id >= b.id || met.count({a.id, b.id})) continue;
        const Eigen::Vector3d pa(a.pose.position), pb(b.pose.position);
        const double distance = (pa - pb).norm();
        if (!(distance < kEncounterDistanceM)) continue;
        met.insert({a.id, b.id});
        encounters.push_back({seconds(msg.utime), a.id, b.id, distance, sighting(lists_of(a.id), msg.utime, pb),
                              sighting(lists_of(b.id), msg.utime, pa)});
      }
    }
  }
  return encounters;
}

// Without any TRACKS the awareness column is "-": there was no tracker to be aware with.
void write_encounters(const EncounterReport& report, const fs::path& out, std::vector<std::string>& written) {
  Table t(out / "encounters.csv",
          "t_s,id,other_id,distance_m,id_track_error_m,id_track_unseen,other_track_error_m,other_track_unseen,"
          "awareness",
          written);
  for (const Encounter& e : report.encounters) {
    t.row("%.3f,%d,%d,%.4f,%.4f,%d,%.4f,%d,%s", e.t_s, e.id, e.other_id, e.distance_m, e.by_id.error_m,
          int(e.by_id.unseen), e.by_other.error_m, int(e.by_other.unseen),
          report.tracks_logged ? to_string(e.awareness()) : "-");
  }
  t.close();
}

LogData read_run_log(const std::string& log_path) {
  LogData log;
  try {
    log = read_log(log_path);
  } catch (const std::runtime_error& e) {
    throw AnalysisError(e.what());
  }
  if (log.truth.empty()) {
    throw AnalysisError(log_path + ": no WORLD/WORLD_TRUTH event" +
                        (log.damage.empty() ? ": nothing to analyse" : " before the damage: " + log.damage));
  }
  return log;
}

}  // namespace

const char* to_string(Awareness awareness) {
  switch (awareness) {
    case Awareness::mutual: return "mutual";
    case Awareness::one_sided: return "one-sided";
    case Awareness::neither: return "neither";
  }
  return "?";
}

Awareness Encounter::awareness() const {
  if (by_id.saw() && by_other.saw()) return Awareness::mutual;
  return by_id.saw() || by_other.saw() ? Awareness::one_sided : Awareness::neither;
}

EncounterCounts EncounterCounts::of(const std::vector<Encounter>& encounters) {
  EncounterCounts counts;
  for (const Encounter& e : encounters) counts.add(e);
  return counts;
}

void EncounterCounts::add(const Encounter& e) {
  switch (e.awareness()) {
    case Awareness::mutual: ++mutual; break;
    case Awareness::one_sided: ++one_sided; break;
    case Awareness::neither: ++neither; break;
  }
}

EncounterCounts& EncounterCounts::operator+=(const EncounterCounts& other) {
  mutual += other.mutual;
  one_sided += other.one_sided;
  neither += other.neither;
  return *this;
}

EncounterReport encounters_of_run(const std::string& run_dir, std::string* damage) {
  const LogData log = read_run_log((fs::path(run_dir) / "run.lcmlog").string());
  if (damage) *damage = log.damage;
  return {find_encounters(log), !log.tracks.empty()};
}

AnalysisReport analyze_run(const std::string& run_dir, const AnalysisOptions& options) {
  const RunResult result = read_result(run_dir);
  const sim::Scenario scenario = rebuild_scenario(result, options.scenario_file);
  const std::string log_path = (fs::path(run_dir) / "run.lcmlog").string();
  const LogData log = read_run_log(log_path);
  check_matches(scenario, log, log_path);

  const fs::path out = options.out_dir.empty() ? fs::path(run_dir) : fs::path(options.out_dir);
  std::error_code error;
  fs::create_directories(out, error);
  if (error) throw AnalysisError(out.string() + ": cannot create the output folder: " + error.message());

  AnalysisReport report;
  report.damage = log.damage;
  write_paths(log, out, report.files);
  write_nearest(log, out, report.files);
  report.observed = write_observed(scenario, result, log, out, report.files);
  write_obstacles(log, out, report.files);
  write_yaw_modes(log, out, report.files);
  write_collisions(result, log, out, report.files);
  report.encounters = {find_encounters(log), !log.tracks.empty()};
  write_encounters(report.encounters, out, report.files);
  write_facts(scenario, result, log, out, report.files);
  return report;
}

}  // namespace mpcde::analysis
