// The simulator-side flight bridge: ODOMETRY, TRAJECTORY, YAW_PLAN and the optimiser's status (its
// sign of life) in, SETPOINT out for the simulator's controller. A bridge to a real flight stack would be another shell around the same
// SetpointGenerator.
#pragma once

#include "mpcde/flight_bridge/setpoint_generator.hpp"

#include "mpcde/module_status_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/polynomial_trajectory_t.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"
#include "mpcde/yaw_plan_t.hpp"

namespace mpcde::flight_bridge {

struct Params {
  double setpoint_rate_hz = 50;
  GeneratorParams generator;
  void declare(ParamSet& p);
};

class FlightBridgeModule : public Module {
 public:
  using Params = flight_bridge::Params;
  FlightBridgeModule(ModuleContext context, Params params);

 private:
  void on_odometry(const odometry_t& msg);
  void on_trajectory(const polynomial_trajectory_t& msg);
  void on_yaw_plan(const yaw_plan_t& msg);
  void on_planner_status(const module_status_t& msg);
  void publish_setpoint(int64_t now);

  Params params_;
  SetpointGenerator generator_;
  OdometryGate odometry_gate_;
  int64_t last_setpoint_utime_ = -1;
  std::string last_reason_;
};

}  // namespace mpcde::flight_bridge
