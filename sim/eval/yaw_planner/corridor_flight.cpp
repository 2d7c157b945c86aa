#include "mpcde/eval/corridor_flight.hpp"

#include "mpcde/yaw_planner/yaw_math.hpp"

#include "mpcde/depth_mapper/mapper.hpp"
#include "mpcde/runtime/messages.hpp"
#include "mpcde/sim/camera.hpp"
#include "mpcde/sim/forest.hpp"
#include "mpcde/sim/observed_area.hpp"

#include <cmath>
#include <optional>
#include <random>

namespace mpcde::yaw_planner {
namespace {

constexpr double kHeight = 1.2, kSpeed = 1.0;
constexpr int kTicksPerSecond = 30;  // depth every 2 ticks (15 Hz), map and plan every 3 (10 Hz)
constexpr int64_t kStartUtime = 1000000;

depth_mapper::DepthImage image_of(const sim::DepthFrame& frame, const sim::CameraSpec& camera,
                                  const Eigen::Isometry3d& camera_pose) {
  const sim::Intrinsics k = sim::intrinsics_of(camera);
  depth_mapper::DepthImage image;
  image.width = frame.width;
  image.height = frame.height;
  image.fx = k.fx;
  image.fy = k.fy;
  image.cx = k.cx;
  image.cy = k.cy;
  image.min_range_m = camera.min_range_m;
  image.max_range_m = camera.max_range_m;
  image.camera_to_world = camera_pose;
  image.depth_m = frame.depth_m.data();
  return image;
}

}  // namespace

double FlightPart::share(Mode mode) const {
  return cycles && modes.count(mode) ? double(modes.at(mode)) / cycles : 0.0;
}

sim::World corridor_world(const CorridorCourse& course, uint64_t seed) {
  sim::ForestSpec spec = sim::forest_preset("medium");
  spec.region_min = Eigen::Vector2d(course.start_x - 3, -8);
  spec.region_max = Eigen::Vector2d(course.end_x + 3, 8);
  spec.count = 0;
  for (double x = course.start_x - 3; x <= course.end_x + 3; x += 0.25) {
    spec.keep_out.push_back(
        {{x, 0.0},
         x < course.narrow_from_x ? course.clearing_half_width_m : course.corridor_half_width_m});
  }
  sim::Bounds bounds;
  bounds.min = Eigen::Vector3d(-12, -12, 0);
  bounds.max = Eigen::Vector3d(12, 12, 3);
  return sim::World(bounds, sim::generate_forest(spec, seed));
}

FlightResult fly_corridor(const CorridorCourse& course, const sim::World& world,
                          const PlannerParams& params) {
  const sim::CameraSpec camera;
  const sim::CameraRenderer renderer(camera);
  const Eigen::Isometry3d body_to_camera = sim::body_to_camera_optical();
  depth_mapper::Mapper mapper{depth_mapper::MapperSettings{}};
  sim::ObservedArea observed(world.bounds());
  YawPlanner planner(params);
  std::mt19937_64 rng(7);
  const double flight_s = (course.end_x - course.start_x) / kSpeed;
  // It goes on beyond the flight, so that the safe time near the end is not cut by its end.
  trajectory::PolynomialTrajectory::Coefficients c =
      trajectory::PolynomialTrajectory::Coefficients::Zero();
  c.col(0) = Eigen::Vector3d(course.start_x, 0, kHeight);
  c.col(1) = Eigen::Vector3d(kSpeed, 0, 0);
  const trajectory::PolynomialTrajectory trajectory(kStartUtime, {flight_s + 10}, {c});

  FlightResult result;
  std::optional<local_map::LocalMap> map;
  std::optional<YawPlan> plan;
  double yaw = 0;
  for (int tick = 0; tick <= int(flight_s * kTicksPerSecond); ++tick) {
    const int64_t now = kStartUtime + seconds_to_utime(double(tick) / kTicksPerSecond);
    const Eigen::Vector3d position = trajectory.at_utime(now).position;
    if (plan) yaw = plan->yaw_at(now).value_or(plan->yaw.back());
    Eigen::Isometry3d body = Eigen::Isometry3d::Identity();
    body.translation() = position;
    body.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Isometry3d camera_pose = body * body_to_camera;
    if (tick % 2 == 0) {
      const sim::DepthFrame frame = renderer.render_depth(world, {}, camera_pose, rng);
      mapper.centre_on(position);
      mapper.integrate(image_of(frame, camera, camera_pose));
      observed.observe(world, camera_pose, sim::intrinsics_of(camera), camera.max_range_m);
    }
    if (tick % 3 != 0) continue;
    map = mapper.local_map(0.15);
    PlannerInput input;
    input.now_utime = now;
    input.position = position;
    input.measured_yaw = yaw;
    input.map = &*map;
    input.trajectory = &trajectory;
    input.speed_limit_mps = kSpeed;
    plan = planner.plan(input);
    FlightPart& part = position.x() < course.narrow_from_x ? result.clearing : result.corridor;
    ++part.cycles;
    ++part.modes[plan->mode];
    part.mean_heading_offset_rad += std::abs(yaw_difference(yaw, 0));
    if (now - kStartUtime > 2000000) {
      part.least_safe_time_s = std::min(part.least_safe_time_s, plan->safe_time_s);
      part.short_safe_time_cycles += plan->safe_time_s < 1.0;
    }
  }
  for (FlightPart* part : {&result.clearing, &result.corridor}) {
    part->mean_heading_offset_rad /= std::max(1, part->cycles);
  }
  result.observed_m2 = observed.area_m2();
  return result;
}

}  // namespace mpcde::yaw_planner
