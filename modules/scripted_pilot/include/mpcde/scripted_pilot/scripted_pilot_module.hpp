// The scripted pilot's LCM shell: flies its mission's straight line, no perception at all.
#pragma once

#include "mpcde/scripted_pilot/straight_line.hpp"

#include "mpcde/mission_v3_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"

#include <optional>

namespace mpcde::scripted_pilot {

struct Params {
  double setpoint_rate_hz = 50;
  void declare(ParamSet& p);
};

class ScriptedPilotModule : public Module {
 public:
  using Params = scripted_pilot::Params;
  ScriptedPilotModule(ModuleContext context, Params params);

 private:
  void on_odometry(const odometry_t& msg);
  void on_mission(const mission_v3_t& msg);

  Params params_;
  OdometryGate odometry_gate_;
  std::optional<mission_v3_t> mission_;
  std::optional<StraightLine> line_;
  int64_t line_start_utime_ = 0;
  int64_t last_setpoint_utime_ = -1;
  std::optional<Setpoint> hold_;
};

}  // namespace mpcde::scripted_pilot
