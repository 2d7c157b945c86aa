// The depth mapper's queryable map (local_map::LocalMap, rebuilt from LOCAL_MAP) seen through
// the optimiser's DistanceField interface.
#pragma once

#include "mpcde/traj_optimizer/environment.hpp"

#include "mpcde/local_map/local_map.hpp"
#include "mpcde/local_map_t.hpp"

namespace mpcde::traj_optimizer {

class LocalMapField : public DistanceField {
 public:
  // Throws std::invalid_argument on a malformed or empty map.
  explicit LocalMapField(const local_map_t& msg);

  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const override;
  bool is_unknown(const Eigen::Vector3d& p) const override;
  MapWindow window() const override { return window_; }

 private:
  local_map::LocalMap map_;
  MapWindow window_;
};

}  // namespace mpcde::traj_optimizer
