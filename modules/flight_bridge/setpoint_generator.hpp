// What the flight controller should fly now: the current trajectory and yaw plan sampled into a
// flat-output setpoint, with a watchdog that brakes to a hover when the trajectory runs out and
// holds when odometry goes stale. Pure: the simulator's bridge and a real flight stack's bridge
// (PX4 offboard) both wrap this same class.
#pragma once

#include "polynomial_trajectory.hpp"

#include "mpcde/flight_setpoint_t.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mpcde::flight_bridge {

struct GeneratorParams {
  double odometry_timeout_s = 0.2;   // odometry older than this: hold position
  double yaw_plan_timeout_s = 0.5;   // a yaw plan older than its horizon by this: heading yaw
  double brake_decel_mps2 = 2.0;     // deceleration when braking to a hover
  double heading_min_speed_mps = 0.2;  // below this the trajectory's heading is not followed
};

enum class Mode { kTrack, kHover, kBrake };

struct Setpoint {
  Eigen::Vector3d position, velocity, acceleration, jerk;
  double yaw = 0, yaw_rate = 0;
  Mode mode = Mode::kHover;
  std::string reason;  // why not tracking ("" when tracking)
};

struct YawPlan {
  int64_t start_utime = 0;
  double step_s = 0.1;
  std::vector<double> yaw, yaw_rate;  // rad, rad/s
};

class SetpointGenerator {
 public:
  explicit SetpointGenerator(GeneratorParams params) : params_(params) {}

  void set_odometry(int64_t utime, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                    double yaw);
  void set_trajectory(trajectory::PolynomialTrajectory trajectory);
  void set_yaw_plan(YawPlan plan);

  // The setpoint for NOW; nullopt before the first odometry (nowhere to hover yet).
  std::optional<Setpoint> update(int64_t now);

 private:
  struct Brake {
    int64_t start_utime;
    Eigen::Vector3d position, velocity;
  };
  std::optional<double> planned_yaw(int64_t now, double* rate) const;
  Setpoint braking(int64_t now, const std::string& reason);
  Setpoint holding(const Eigen::Vector3d& position, const std::string& reason) const;

  GeneratorParams params_;
  std::optional<int64_t> odometry_utime_;
  Eigen::Vector3d odometry_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d odometry_velocity_ = Eigen::Vector3d::Zero();
  std::optional<trajectory::PolynomialTrajectory> trajectory_;
  std::optional<YawPlan> yaw_plan_;
  std::optional<Brake> brake_;
  double last_yaw_ = 0;
};

// Wraps ANGLE to (-pi, pi].
double wrap_angle(double angle);

// The SETPOINT message for SP at UTIME.
flight_setpoint_t to_message(const Setpoint& sp, int64_t utime);

}  // namespace mpcde::flight_bridge
