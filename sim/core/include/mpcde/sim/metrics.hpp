// Outcome of a run from the truth: collisions, clearances, arrival, path length, observed area.
#pragma once

#include "mpcde/sim/scenario.hpp"
#include "mpcde/sim/world.hpp"

#include <nlohmann/json.hpp>

#include <limits>
#include <string>
#include <vector>

namespace mpcde::sim {

struct CollisionEvent {
  double time_s = 0;
  std::string kind;        // "drone", "obstacle" or "bounds"
  std::vector<int> ids;    // drone ids involved
  int obstacle = -1;       // obstacle index for kind "obstacle"
};

struct DroneOutcome {
  int id = 0;
  bool reached_goal = false;
  double time_to_goal_s = -1;  // -1 when not reached
  bool collided = false;
  double min_obstacle_clearance_m = std::numeric_limits<double>::infinity();  // surface to surface
  double path_length_m = 0;
  double observed_area_m2 = 0;
};

class RunMetrics {
 public:
  RunMetrics(const Scenario& scenario, const World& world);

  // Records the true positions at TIME_S (one entry per drone, in scenario order) and returns
  // the collisions that began now. A collided drone is marked and keeps its first event only.
  std::vector<CollisionEvent> update(double time_s, const std::vector<Eigen::Vector3d>& positions);

  bool all_done() const;  // every drone arrived or collided
  std::vector<DroneOutcome>& drones() { return drones_; }
  const std::vector<DroneOutcome>& drones() const { return drones_; }
  const std::vector<CollisionEvent>& collisions() const { return collisions_; }
  double min_interdrone_distance_m() const { return min_interdrone_; }
  bool success() const;

  // The deterministic part of result.json (no wall-clock figures).
  nlohmann::json to_json(double sim_time_s) const;

 private:
  const Scenario& scenario_;
  const World& world_;
  std::vector<DroneOutcome> drones_;
  std::vector<Eigen::Vector3d> last_;
  std::vector<CollisionEvent> collisions_;
  std::vector<std::vector<bool>> pair_collided_;
  double min_interdrone_ = std::numeric_limits<double>::infinity();
  bool first_update_ = true;
};

}  // namespace mpcde::sim
