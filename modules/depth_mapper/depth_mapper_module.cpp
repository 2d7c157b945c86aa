#include "mpcde/depth_mapper/depth_mapper_module.hpp"

#include "mpcde/runtime/channels.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/messages.hpp"

#include <cmath>
#include <string>

namespace mpcde::depth_mapper {
namespace {

constexpr int kMaxImageSide = 4096;  // pixels; larger is not a depth camera of this system
// A quaternion this far from unit length is garbage, not rounding: the image is rejected.
// Nearer, it is renormalised with a warning.
constexpr double kMaxQuaternionNormError = 0.1;
constexpr double kQuaternionNormTolerance = 1e-6;

}  // namespace

void Params::declare(ParamSet& p) {
  WindowShape& w = mapper.window;
  OccupancyModel& m = mapper.model;
  p.add("resolution_m", w.resolution_m, "m", 0.02, 1.0, "cell edge of the local map");
  p.add("window_xy_m", w.xy_m, "m", 1, 100,
        "side of the square window centred on the vehicle (rounded to whole cells)");
  p.add("window_z_min_m", w.lowest_z_m, "m", -100, 100,
        "height of the centres of the lowest layer of cells (the window is fixed in z)");
  p.add("window_z_max_m", w.highest_z_m, "m", -100, 100,
        "height of the centres of the highest layer of cells");
  p.add("max_range_m", mapper.max_range_m, "m", 0.1, 100,
        "z-depth beyond which returns are not integrated, only clear space up to it (the "
        "camera's own max range applies too)");
  p.add("no_return_clear_m", mapper.no_return_clear_m, "m", 0, 100,
        "z-depth cleared along a pixel without a return whose 8 neighbours have none either; "
        "0: never");
  p.add("hit_probability", m.hit, "", 0.5, 1, "occupancy probability of a cell holding a return");
  p.add("miss_probability", m.miss, "", 0, 0.5,
        "occupancy probability of a cell a ray passed through");
  p.add("min_probability", m.min, "", 0, 0.5, "lowest occupancy probability a cell can reach");
  p.add("max_probability", m.max, "", 0.5, 1, "highest occupancy probability a cell can reach");
  p.add("occupied_probability", m.occupied, "", 0, 1, "at or above: the cell is occupied");
  p.add("free_probability", m.free, "", 0, 1,
        "at or below: the cell is free; between the two thresholds (or never seen): unknown");
  p.add("outlier_min_neighbours", mapper.outlier_min_neighbours, "", 0, 26,
        "of the 26 cells around a return's cell, how many must hold returns too for it to count "
        "(isolated returns are dropped); 0: keep all");
  p.add("publish_rate_hz", publish_rate_hz, "Hz", 0.1, 1000,
        "LOCAL_MAP rate in module time (at most one map per depth image)");
  p.add("inflation_radius_m", inflation_radius_m, "m", 0, 5,
        "vehicle radius subtracted from the distances of local_map() (tests, evaluation); "
        "LOCAL_MAP carries no radius: each consumer applies its own");
}

DepthMapperModule::DepthMapperModule(ModuleContext context, Params params)
    : Module("depth_mapper", context),
      params_(params),
      mapper_(params.mapper),
      publish_schedule_(params.publish_rate_hz) {
  subscribe(channels::kDepth, &DepthMapperModule::on_depth);
  subscribe(channels::kOdometry, &DepthMapperModule::on_odometry);
}

void DepthMapperModule::on_odometry(const odometry_t& msg) {
  if (const std::string why = odometry_gate_.check(msg); !why.empty()) throw BadInput(why);
  vehicle_position_ =
      Eigen::Vector3d(msg.pose.position[0], msg.pose.position[1], msg.pose.position[2]);
}

DepthImage DepthMapperModule::checked_image(const depth_image_t& msg) {
  if (msg.utime <= last_depth_utime_) {
    throw BadInput("depth image not newer than the last one (utime " + std::to_string(msg.utime) +
                   " <= " + std::to_string(last_depth_utime_) + ")");
  }
  const camera_intrinsics_t& k = msg.intrinsics;
  if (k.width < 1 || k.width > kMaxImageSide || k.height < 1 || k.height > kMaxImageSide) {
    throw BadInput("depth image of " + std::to_string(k.width) + " x " + std::to_string(k.height) +
                   " pixels (1 to " + std::to_string(kMaxImageSide) + " a side)");
  }
  if (msg.num_pixels != k.width * k.height || !array_consistent(msg.depth_m, msg.num_pixels)) {
    throw BadInput("depth image holds " + std::to_string(msg.depth_m.size()) + " depths (" +
                   std::to_string(msg.num_pixels) + " claimed) for " + std::to_string(k.width) +
                   " x " + std::to_string(k.height) + " pixels");
  }
  if (!(std::isfinite(k.fx) && k.fx > 0 && std::isfinite(k.fy) && k.fy > 0 &&
        std::isfinite(k.cx) && std::isfinite(k.cy))) {
    throw BadInput("depth image intrinsics not finite or focal lengths not positive");
  }
  if (!(std::isfinite(msg.min_range_m) && std::isfinite(msg.max_range_m) &&
        msg.min_range_m >= 0 && msg.min_range_m < msg.max_range_m)) {
    throw BadInput("depth image ranges need 0 <= min_range_m < max_range_m");
  }
  if (!is_finite(msg.camera_pose)) throw BadInput("non-finite camera pose");
  if (!within(msg.camera_pose.position, kMaxPlausibleDistanceM)) {
    throw BadInput("camera pose beyond 100 km");
  }
  const double norm_error = quaternion_norm_error(msg.camera_pose);
  if (std::abs(norm_error) > kMaxQuaternionNormError) {
    throw BadInput("camera pose quaternion of norm " + std::to_string(1 + norm_error));
  }
  if (std::abs(norm_error) > kQuaternionNormTolerance) {
    warn("renormalised a camera pose quaternion of norm " + std::to_string(1 + norm_error));
  }
  DepthImage image;
  image.width = k.width;
  image.height = k.height;
  image.fx = k.fx;
  image.fy = k.fy;
  image.cx = k.cx;
  image.cy = k.cy;
  image.min_range_m = msg.min_range_m;
  image.max_range_m = msg.max_range_m;
  image.camera_to_world = to_isometry(msg.camera_pose);  // normalises the quaternion
  image.depth_m = msg.depth_m.data();
  return image;
}

void DepthMapperModule::on_depth(const depth_image_t& msg) {
  const DepthImage image = checked_image(msg);
  last_depth_utime_ = msg.utime;
  mapper_.centre_on(vehicle_position_.value_or(image.camera_to_world.translation()));
  mapper_.integrate(image);

  // With 15 Hz images a 10 Hz map comes every one or two images.
  if (!publish_schedule_.due(msg.utime)) return;
  const OccupancyWindow& window = mapper_.window();
  publish(channels::kLocalMap, encode_local_map(window.geometry(), window.states(), msg.utime));
}

}  // namespace mpcde::depth_mapper
