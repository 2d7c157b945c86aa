#include "mpcde/sim/metrics.hpp"

#include <cmath>

namespace mpcde::sim {

RunMetrics::RunMetrics(const Scenario& scenario, const World& world)
    : scenario_(scenario), world_(world) {
  for (const DroneSpec& d : scenario.drones) {
    DroneOutcome outcome;
    outcome.id = d.id;
    drones_.push_back(outcome);
    last_.push_back(d.start);
  }
  pair_collided_.assign(drones_.size(), std::vector<bool>(drones_.size(), false));
}

std::vector<CollisionEvent> RunMetrics::update(double time_s,
                                               const std::vector<Eigen::Vector3d>& positions) {
  std::vector<CollisionEvent> events;
  const double radius = scenario_.vehicle.radius_m;
  const Bounds& bounds = scenario_.bounds;
  for (std::size_t i = 0; i < drones_.size(); ++i) {
    DroneOutcome& d = drones_[i];
    const Eigen::Vector3d& p = positions[i];
    if (!first_update_) d.path_length_m += (p - last_[i]).norm();
    last_[i] = p;
    if (d.collided) continue;
    const double clearance = world_.obstacle_distance(p) - radius;
    d.min_obstacle_clearance_m = std::min(d.min_obstacle_clearance_m, clearance);
    if (!d.reached_goal && (p - scenario_.drones[i].goal).norm() <= scenario_.goal_tolerance_m) {
      d.reached_goal = true;
      d.time_to_goal_s = time_s;
    }
    if (clearance < 0) {
      events.push_back({time_s, "obstacle", {d.id}, world_.nearest_obstacle(p)});
      d.collided = true;
    } else if ((p.array() - radius < bounds.min.array()).any() ||
               (p.array() + radius > bounds.max.array()).any()) {
      events.push_back({time_s, "bounds", {d.id}, -1});
      d.collided = true;
    }
  }
  for (std::size_t i = 0; i < drones_.size(); ++i) {
    for (std::size_t j = i + 1; j < drones_.size(); ++j) {
      const double distance = (positions[i] - positions[j]).norm();
      min_interdrone_ = std::min(min_interdrone_, distance);
      if (distance < 2 * radius && !pair_collided_[i][j]) {
        pair_collided_[i][j] = true;
        drones_[i].collided = drones_[j].collided = true;
        events.push_back({time_s, "drone", {drones_[i].id, drones_[j].id}, -1});
      }
    }
  }
  first_update_ = false;
  collisions_.insert(collisions_.end(), events.begin(), events.end());
  return events;
}

bool RunMetrics::all_done() const {
  for (const DroneOutcome& d : drones_) {
    if (!d.reached_goal && !d.collided) return false;
  }
  return true;
}

bool RunMetrics::success() const {
  for (const DroneOutcome& d : drones_) {
    if (!d.reached_goal || d.collided) return false;
  }
  return collisions_.empty();
}

nlohmann::json RunMetrics::to_json(double sim_time_s) const {
  // JSON has no infinity: a distance never measured is written as null.
  auto finite_or_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  nlohmann::json out;
  out["scenario"] = scenario_.name;
  out["seed"] = scenario_.seed;
  // With these three, load_scenario() rebuilds the scenario exactly (the log tools do).
  out["scenario_file"] = scenario_.source;
  out["overrides"] = scenario_.overrides;
  out["success"] = success();
  out["sim_time_s"] = sim_time_s;
  out["min_interdrone_distance_m"] = finite_or_null(min_interdrone_);
  out["comm_model"] = comm_model_name(scenario_.comm.model);
  out["pilot"] = scenario_.pilot;
  out["obstacle_count"] = scenario_.obstacles.size();
  out["collisions"] = nlohmann::json::array();
  for (const CollisionEvent& c : collisions_) {
    nlohmann::json e{{"time_s", c.time_s}, {"kind", c.kind}, {"ids", c.ids}};
    if (c.kind == "obstacle") e["obstacle"] = c.obstacle;
    out["collisions"].push_back(e);
  }
  out["drones"] = nlohmann::json::array();
  for (const DroneOutcome& d : drones_) {
    out["drones"].push_back({{"id", d.id},
                             {"reached_goal", d.reached_goal},
                             {"time_to_goal_s", d.reached_goal ? nlohmann::json(d.time_to_goal_s)
                                                               : nlohmann::json()},
                             {"collided", d.collided},
                             {"min_obstacle_clearance_m", finite_or_null(d.min_obstacle_clearance_m)},
                             {"path_length_m", d.path_length_m},
                             {"observed_area_m2", d.observed_area_m2}});
  }
  return out;
}

}  // namespace mpcde::sim
