#include "mpcde/logs/foxglove_scene.hpp"

#include "mpcde/detection_list_t.hpp"
#include "mpcde/geometry/camera_model.hpp"
#include "mpcde/local_map_t.hpp"
#include "mpcde/logs/log_reader.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/runtime/decoding.hpp"
#include "mpcde/track_list_t.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"
#include "mpcde/world_obstacles_t.hpp"
#include "mpcde/world_truth_t.hpp"

#include <Eigen/Eigenvalues>
#include <openssl/evp.h>

#include <cmath>
#include <cstring>
#include <optional>

namespace mpcde::logs {
namespace {

using Json = nlohmann::ordered_json;

constexpr double kBodyDiameterM = 0.3;     // drawn size of a drone
constexpr double kTrajectoryStepS = 0.1;   // sampling of a drawn trajectory

// BYTES as a Msg, or nullopt (runtime's decode_message: never throws).
template <class Msg>
std::optional<Msg> decode(const std::vector<uint8_t>& bytes) {
  return decode_message<Msg>(bytes.data(), int(bytes.size()));
}

Json stamp(int64_t utime) {
  const int64_t us = std::max<int64_t>(utime, 0);
  return {{"sec", us / 1000000}, {"nsec", (us % 1000000) * 1000}};
}

Json vec3(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }

Json pose(double x, double y, double z) {
  return {{"position", vec3(x, y, z)}, {"orientation", {{"x", 0}, {"y", 0}, {"z", 0}, {"w", 1}}}};
}

// A colour of its own per drone, steps round the hue circle.
Json drone_colour(int id, double alpha = 1.0) {
  const double h = std::fmod(id * 0.618034, 1.0) * 6;
  const double x = 1 - std::abs(std::fmod(h, 2) - 1);
  double r = 0, g = 0, b = 0;
  switch (int(h)) {
    case 0: r = 1, g = x; break;
    case 1: r = x, g = 1; break;
    case 2: g = 1, b = x; break;
    case 3: g = x, b = 1; break;
    case 4: r = x, b = 1; break;
    default: r = 1, b = x; break;
  }
  return {{"r", r}, {"g", g}, {"b", b}, {"a", alpha}};
}

Json entity(int64_t utime, const std::string& frame, const std::string& id) {
  return {{"timestamp", stamp(utime)}, {"frame_id", frame}, {"id", id}, {"lifetime", stamp(0)},
          {"frame_locked", true}, {"metadata", Json::array()}, {"arrows", Json::array()},
          {"cubes", Json::array()}, {"spheres", Json::array()}, {"cylinders", Json::array()},
          {"lines", Json::array()}, {"triangles", Json::array()}, {"texts", Json::array()},
          {"models", Json::array()}};
}

Json line_list(const Json& points, const Json& colour, double thickness) {
  return {{"type", 2}, {"pose", pose(0, 0, 0)}, {"thickness", thickness}, {"scale_invariant", false},
          {"points", points}, {"color", colour}, {"colors", Json::array()}, {"indices", Json::array()}};
}

SceneMessage scene_update(const std::string& topic, std::vector<Json> entities) {
  return {topic, "foxglove.SceneUpdate", {{"deletions", Json::array()}, {"entities", entities}}};
}

Json transform(int64_t utime, const std::string& child, const pose_t& p) {
  // pose_t's quaternion is w, x, y, z.
  return {{"timestamp", stamp(utime)}, {"parent_frame_id", "world"}, {"child_frame_id", child},
          {"translation", vec3(p.position[0], p.position[1], p.position[2])},
          {"rotation", {{"x", p.orientation[1]}, {"y", p.orientation[2]}, {"z", p.orientation[3]}, {"w", p.orientation[0]}}}};
}

Json obstacles(int64_t utime, const world_obstacles_t& msg) {
  Json e = entity(utime, "world", "obstacles");
  const Json grey = {{"r", 0.55}, {"g", 0.45}, {"b", 0.35}, {"a", 1.0}};
  Json edges = Json::array();
  for (const obstacle_t& o : msg.obstacles) {
    const double h = o.z_max - o.z_min, mid = 0.5 * (o.z_min + o.z_max);
    if (o.shape == obstacle_t::SHAPE_CYLINDER) {
      e["cylinders"].push_back({{"pose", pose(o.center[0], o.center[1], mid)},
                                {"size", vec3(2 * o.radius, 2 * o.radius, h)},
                                {"bottom_scale", 1},
                                {"top_scale", 1},
                                {"color", grey}});
      continue;
    }
    // A prism: its footprint at the bottom and the top, and its vertical edges.
    const int n = o.num_vertices;
    for (int k = 0; k < n; ++k) {
      const int next = (k + 1) % n;
      for (double z : {o.z_min, o.z_max}) {
        edges.push_back(vec3(o.vertex_x[k], o.vertex_y[k], z));
        edges.push_back(vec3(o.vertex_x[next], o.vertex_y[next], z));
      }
      edges.push_back(vec3(o.vertex_x[k], o.vertex_y[k], o.z_min));
      edges.push_back(vec3(o.vertex_x[k], o.vertex_y[k], o.z_max));
    }
  }
  if (!edges.empty()) e["lines"].push_back(line_list(edges, grey, 0.04));
  return e;
}

// The default camera's view (CameraModel): its range and the corners of its field of view, as
// edges in the optical frame (z forward, x right, y down).
Json camera_cone(int64_t utime, int drone) {
  const geometry::CameraModel camera;
  const double r = camera.range_m, x = std::tan(camera.horizontal_fov_rad / 2) * r,
               y = std::tan(camera.vertical_fov_rad / 2) * r;
  const Json corners[4] = {vec3(-x, -y, r), vec3(x, -y, r), vec3(x, y, r), vec3(-x, y, r)};
  Json edges = Json::array();
  for (int k = 0; k < 4; ++k) {
    edges.push_back(vec3(0, 0, 0));
    edges.push_back(corners[k]);
    edges.push_back(corners[k]);
    edges.push_back(corners[(k + 1) % 4]);
  }
  Json e = entity(utime, "drone" + std::to_string(drone) + "_camera", "drone " + std::to_string(drone) + " camera");
  e["lines"].push_back(line_list(edges, drone_colour(drone, 0.6), 0.02));
  return e;
}

Json body(int64_t utime, int drone) {
  Json e = entity(utime, "drone" + std::to_string(drone), "drone " + std::to_string(drone));
  e["spheres"].push_back({{"pose", pose(0, 0, 0)},
                          {"size", vec3(kBodyDiameterM, kBodyDiameterM, kBodyDiameterM / 2)},
                          {"color", drone_colour(drone)}});
  return e;
}

std::optional<Json> trajectory(int64_t utime, int drone, const polynomial_trajectory_t& msg) {
  const auto t = trajectory::PolynomialTrajectory::from_message(msg, nullptr);
  if (!t) return std::nullopt;
  Json points = Json::array();
  for (double s = 0;; s += kTrajectoryStepS) {
    const Eigen::Vector3d p = t->at(std::min(s, t->duration())).position;
    points.push_back(vec3(p.x(), p.y(), p.z()));
    if (s >= t->duration()) break;
  }
  Json e = entity(utime, "world", "trajectory");
  e["lines"].push_back({{"type", 0}, {"pose", pose(0, 0, 0)}, {"thickness", 0.03}, {"scale_invariant", false},
                        {"points", points}, {"color", drone_colour(drone)}, {"colors", Json::array()},
                        {"indices", Json::array()}});
  return e;
}

// Each track as the ellipsoid of its position's covariance at two standard deviations: a sphere
// scaled along the covariance's principal axes, turned onto them.
Json tracks(int64_t utime, int drone, const track_list_t& msg) {
  Json e = entity(utime, "world", "tracks");
  for (const track_t& t : msg.tracks) {
    Eigen::Matrix3d c;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) c(i, j) = t.covariance[6 * i + j];  // the position block of [p, v]
    }
    if (!c.allFinite()) continue;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (c + c.transpose()));
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) *= -1;  // a rotation, not a reflection
    const Eigen::Quaterniond q(axes);
    const Eigen::Vector3d size = 4 * eig.eigenvalues().cwiseMax(0).cwiseSqrt();
    Json sphere = {{"pose", pose(t.position[0], t.position[1], t.position[2])},
                   {"size", vec3(size.x(), size.y(), size.z())},
                   {"color", drone_colour(drone, t.status == track_t::STATUS_ACTIVE ? 0.7 : 0.3)}};
    sphere["pose"]["orientation"] = {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}};
    e["spheres"].push_back(sphere);
  }
  return e;
}

std::string base64(const std::string& bytes) {
  std::string out(4 * ((bytes.size() + 2) / 3) + 1, '\0');
  const int n = EVP_EncodeBlock(reinterpret_cast<unsigned char*>(out.data()),
                                reinterpret_cast<const unsigned char*>(bytes.data()), int(bytes.size()));
  out.resize(std::size_t(n));
  return out;
}

// The occupied cells of a drone's local map, as a point cloud of their centres (x, y, z float32).
std::optional<SceneMessage> occupied_cells(int64_t utime, int drone, const local_map_t& msg) {
  const long cells = long(msg.size[0]) * msg.size[1] * msg.size[2];
  if (msg.size[0] <= 0 || msg.size[1] <= 0 || msg.size[2] <= 0 || !(msg.resolution_m > 0)) return std::nullopt;
  std::string data;
  long cell = 0;
  for (int r = 0; r < msg.num_runs && cell < cells; ++r) {
    const long run = std::min<long>(std::max(msg.run_length[r], 0), cells - cell);
    if (msg.run_state[r] == local_map_t::CELL_OCCUPIED) {
      for (long k = cell; k < cell + run; ++k) {
        const long i = k % msg.size[0], j = (k / msg.size[0]) % msg.size[1], l = k / (long(msg.size[0]) * msg.size[1]);
        const float centre[3] = {float(msg.origin[0] + (i + 0.5) * msg.resolution_m),
                                 float(msg.origin[1] + (j + 0.5) * msg.resolution_m),
                                 float(msg.origin[2] + (l + 0.5) * msg.resolution_m)};
        data.append(reinterpret_cast<const char*>(centre), sizeof centre);  // little-endian, as the host
      }
    }
    cell += run;
  }
  Json fields = Json::array();
  for (int a = 0; a < 3; ++a) fields.push_back({{"name", std::string(1, char('x' + a))}, {"offset", 4 * a}, {"type", 7}});
  return SceneMessage{"/drone" + std::to_string(drone) + "/map", "foxglove.PointCloud",
                      {{"timestamp", stamp(utime)}, {"frame_id", "world"}, {"pose", pose(0, 0, 0)},
                       {"point_stride", 12}, {"fields", fields}, {"data", base64(data)}}};
}

// Per drone, in the truth's order: the distance to the nearest other drone (centre to centre; null
// alone) and the yaw, for plots.
Json swarm_metrics(const world_truth_t& msg) {
  Json drones = Json::array();
  for (const drone_truth_t& d : msg.drones) {
    double nearest = INFINITY;
    for (const drone_truth_t& o : msg.drones) {
      if (o.id == d.id) continue;
      nearest = std::min(nearest, std::hypot(o.pose.position[0] - d.pose.position[0], o.pose.position[1] - d.pose.position[1],
                                             o.pose.position[2] - d.pose.position[2]));
    }
    const double* q = d.pose.orientation;  // w, x, y, z
    const double yaw = std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
    drones.push_back({{"id", d.id}, {"nearest_drone_m", std::isfinite(nearest) ? Json(nearest) : Json(nullptr)},
                      {"yaw_rad", yaw}, {"reached_goal", d.reached_goal}, {"collided", d.collided}});
  }
  return {{"drones", drones}};
}

}  // namespace

const char* const FoxgloveScene::kMetricsSchema = "mpcde.swarm_metrics";

std::string FoxgloveScene::schema_data(const std::string& schema_name) {
  if (schema_name != kMetricsSchema) return Json{{"title", schema_name}, {"type", "object"}}.dump();
  const Json number = {{"type", {"number", "null"}}};
  Json drone = {{"type", "object"}, {"properties", Json::object()}};
  drone["properties"]["id"] = {{"type", "integer"}};
  drone["properties"]["nearest_drone_m"] = number;
  drone["properties"]["yaw_rad"] = number;
  drone["properties"]["reached_goal"] = {{"type", "boolean"}};
  drone["properties"]["collided"] = {{"type", "boolean"}};
  Json schema = {{"$schema", "https://json-schema.org/draft/2020-12/schema"}, {"title", kMetricsSchema},
                 {"type", "object"}, {"properties", Json::object()}};
  schema["properties"]["drones"] = {{"type", "array"}, {"items", drone}};
  return schema.dump();
}

bool FoxgloveScene::due(std::map<int, int64_t>& drawn, int drone, int64_t utime) {
  const auto it = drawn.find(drone);
  if (it != drawn.end() && utime >= it->second && utime - it->second < kRedrawUs) return false;
  drawn[drone] = utime;
  return true;
}

std::vector<SceneMessage> FoxgloveScene::on_message(int64_t utime, const std::string& channel,
                                                    const std::vector<uint8_t>& bytes) {
  std::vector<SceneMessage> out;
  const auto [drone, name] = drone_channel(channel);
  if (channel == "WORLD/WORLD_OBSTACLES") {
    if (const auto msg = decode<world_obstacles_t>(bytes)) out.push_back(scene_update("/world/scene", {obstacles(utime, *msg)}));
  } else if (channel == "WORLD/WORLD_TRUTH") {
    if (const auto msg = decode<world_truth_t>(bytes)) {
      Json transforms = Json::array();
      std::vector<Json> new_bodies;
      for (const drone_truth_t& d : msg->drones) {
        transforms.push_back(transform(utime, "drone" + std::to_string(d.id), d.pose));
        if (due(bodies_drawn_, d.id, utime)) new_bodies.push_back(body(utime, d.id));
      }
      out.push_back({"/tf", "foxglove.FrameTransforms", {{"transforms", transforms}}});
      if (!new_bodies.empty()) out.push_back(scene_update("/world/scene", new_bodies));
      out.push_back({"/world/metrics", FoxgloveScene::kMetricsSchema, swarm_metrics(*msg)});
    }
  } else if (drone > 0 && name == "DETECTIONS") {
    if (const auto msg = decode<detection_list_t>(bytes)) {
      out.push_back({"/tf", "foxglove.FrameTransforms",
                     {{"transforms", {transform(utime, "drone" + std::to_string(drone) + "_camera", msg->camera_pose)}}}});
      if (due(cones_drawn_, drone, utime)) out.push_back(scene_update("/world/scene", {camera_cone(utime, drone)}));
    }
  } else if (drone > 0 && name == "TRAJECTORY") {
    if (const auto msg = decode<polynomial_trajectory_t>(bytes)) {
      if (auto e = trajectory(utime, drone, *msg)) out.push_back(scene_update("/drone" + std::to_string(drone) + "/scene", {*e}));
    }
  } else if (drone > 0 && name == "LOCAL_MAP") {
    if (const auto msg = decode<local_map_t>(bytes)) {
      if (auto cloud = occupied_cells(utime, drone, *msg)) out.push_back(std::move(*cloud));
    }
  } else if (drone > 0 && name == "TRACKS") {
    if (const auto msg = decode<track_list_t>(bytes)) {
      out.push_back(scene_update("/drone" + std::to_string(drone) + "/scene", {tracks(utime, drone, *msg)}));
    }
  }
  return out;
}

}  // namespace mpcde::logs
