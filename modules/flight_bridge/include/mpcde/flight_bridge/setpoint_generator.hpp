// What the flight controller should fly now: the current trajectory and yaw plan sampled into a
// flat-output setpoint, with the failsafe chain: odometry stale -> hold; the trajectory run out
// or the planner silent -> brake from the measured state and hover; the planner silent or the
// odometry stale for land_after_s -> land where it stopped. Pure: the simulator's bridge and a
// real flight stack's bridge (PX4 offboard) both wrap this same class.
#pragma once

#include "mpcde/setpoint/setpoint.hpp"
#include "mpcde/trajectory/polynomial_trajectory.hpp"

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
  // The planner is silent when neither a trajectory nor its status came for this long: what it
  // planned is not flown on (it may lead where the planner would now refuse to go).
  double planner_timeout_s = 1.5;
  double land_after_s = 5.0;      // planner silent or odometry stale this long: land
  double land_speed_mps = 0.5;    // descent rate when landing
  // z in W the descent ends at: above the floor, which the simulator counts a collision within a
  // radius of; a real autopilot's land detector takes over there.
  double land_height_m = 0.3;
};

using setpoint::Mode;

// What the generator commands: the setpoint, and why it is not tracking ("" when it is).
struct Command : setpoint::Setpoint {
  std::string reason;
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
  // The planner is alive at UTIME (its status), as a trajectory from it also says.
  void set_planner_alive(int64_t utime);

  // The setpoint for NOW; nullopt before the first odometry (nowhere to hover yet).
  std::optional<Command> update(int64_t now);

 private:
  struct Brake {
    int64_t start_utime;
    Eigen::Vector3d position, velocity;
  };
  std::optional<double> planned_yaw(int64_t now, double* rate) const;
  // Brakes from the measured state (latched at the first call) and hovers where it stops.
  Command braking(int64_t now, const std::string& reason);
  Command holding(const Eigen::Vector3d& position, const std::string& reason) const;
  // SP, a failsafe that NOW has lasted since failsafe_since_: after land_after_s (when LANDS),
  // the descent from where SP holds.
  Command escalated(int64_t now, Command sp, bool lands);
  void end_failsafe();  // no failsafe that would land is under way

  GeneratorParams params_;
  std::optional<int64_t> odometry_utime_;
  Eigen::Vector3d odometry_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d odometry_velocity_ = Eigen::Vector3d::Zero();
  std::optional<trajectory::PolynomialTrajectory> trajectory_;
  std::optional<YawPlan> yaw_plan_;
  std::optional<Brake> brake_;
  std::optional<int64_t> planner_utime_;     // newest sign of the planner's life
  std::optional<int64_t> failsafe_since_;    // start of the failsafe that would land
  std::optional<Eigen::Vector3d> land_from_; // where the descent began
  double last_yaw_ = 0;
};

}  // namespace mpcde::flight_bridge
