// The depth mapper's LCM shell: DEPTH and ODOMETRY in, LOCAL_MAP out.
#pragma once

#include "mpcde/depth_mapper/mapper.hpp"

#include "mpcde/depth_image_t.hpp"
#include "mpcde/odometry_t.hpp"
#include "mpcde/runtime/inputs.hpp"
#include "mpcde/runtime/module.hpp"
#include "mpcde/runtime/params.hpp"

#include <cstdint>
#include <limits>
#include <optional>

namespace mpcde::depth_mapper {

struct Params {
  MapperSettings mapper;
  double publish_rate_hz = 10;
  double inflation_radius_m = 0.15;
  void declare(ParamSet& p);
};

class DepthMapperModule : public Module {
 public:
  using Params = depth_mapper::Params;
  // Throws std::invalid_argument on inconsistent parameters.
  DepthMapperModule(ModuleContext context, Params params);

  // The current window as the planners rebuild it from LOCAL_MAP (inflation_radius_m applied).
  local_map::LocalMap local_map() const { return mapper_.local_map(params_.inflation_radius_m); }

 private:
  void on_depth(const depth_image_t& msg);
  void on_odometry(const odometry_t& msg);
  // The image as the algorithm takes it; throws BadInput (or warns, for a repairable pose).
  DepthImage checked_image(const depth_image_t& msg);

  Params params_;
  Mapper mapper_;
  std::optional<Eigen::Vector3d> vehicle_position_;  // newest odometry
  int64_t last_depth_utime_ = std::numeric_limits<int64_t>::min();
  OdometryGate odometry_gate_;
  RateSchedule publish_schedule_;
};

}  // namespace mpcde::depth_mapper
