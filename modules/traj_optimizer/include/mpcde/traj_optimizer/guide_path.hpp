// The front end: a collision-free guide path through the map window, by weighted A* on the map's
// own cell lattice (26-connected), then shortened by line-of-sight shortcuts. Its vertices seed
// MINCO's waypoints. Unknown cells are traversable at an extra cost per metre, so the path keeps
// to observed free space when it can and crosses unknown space only when that is much shorter.
// Neighbours block the cells they are predicted to occupy when the drone would get there, so the
// guide already passes them on one side: the swarm penalty alone has no sideways gradient when a
// neighbour sits on the straight line (hovering there, or coming head-on).
#pragma once

#include "mpcde/traj_optimizer/environment.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

namespace mpcde::traj_optimizer {

// The search's own settings; the clearances it keeps are the planner's (Clearances): cells whose
// centre is nearer an obstacle than clearances.obstacle are blocked, and those nearer a
// neighbour than its clearance plus clearances.margin.
struct GuidePathParams {
  // m: the search first keeps this much farther from obstacles, and passes gaps only the
  // clearance leaves open when that finds no path to the target. Through a gap barely wider than
  // two clearances every smooth trajectory comes nearer than the clearance, so its plans fail.
  double gap_margin = 0.05;
  double unknown_cost = 1.0;      // extra cost per metre through unknown space (0: as free)
  double heuristic_weight = 2.0;  // A* heuristic inflation: path cost within this factor of best
  int max_expansions = 200000;    // nodes expanded before the search gives up on the target
};

struct GuidePath {
  std::vector<Eigen::Vector3d> points;  // from the start to the end, at least two
  bool reached_target = false;          // the end is the target (else the closest reachable node)
};

class GuidePathSearch {
 public:
  explicit GuidePathSearch(Clearances clearances, GuidePathParams params = {})
      : clearances_(clearances), params_(params) {}

  // A path from START towards TARGET inside FIELD's window: the first search keeps the clearance
  // plus the gap margin; if it does not reach the target, a second keeps the clearance alone. A
  // target on a blocked cell is moved to the nearest open cell within two clearances that the
  // start has in sight (if none, the nearest); an unreachable one is replaced by the reached
  // node nearest to it. Nullopt when the start lies outside the window or in an
  // obstacle, or no other node can be reached. When the start is nearer an obstacle than the
  // clearance (or the clearance plus the gap margin), cells at least as clear as the start count
  // as open, so the path can lead out.
  // NEIGHBOURS are looked up at the time the drone reaches a cell at SPEED (m/s, > 0) along the
  // path; one already nearer the start than its clearance blocks only what is nearer still.
  // MAX_LENGTH (m) asks for a way no longer than that: a cell no such polyline can pass
  // (|start - c| + |c - target| > MAX_LENGTH, plus a cell diagonal for cells judged by their
  // centres) is not entered, so the search for a short way ends within that ellipsoid instead
  // of exploring the whole window when there is none. A bounded search wants the target or
  // nothing: nullopt when it does not reach it. The caller checks the length it needs.
  std::optional<GuidePath> search(const DistanceField& field, const Eigen::Vector3d& start,
                                  const Eigen::Vector3d& target,
                                  const std::vector<PredictedNeighbour>& neighbours = {},
                                  double speed = 1.0,
                                  double max_length = std::numeric_limits<double>::infinity());

 private:
  struct Node {
    float cost = 0;          // from the start
    int32_t parent = -1;
    uint32_t search_id = 0;  // the search that last touched the node; older values are stale
    uint8_t state = 0;       // one of the kState constants of guide_path.cpp
  };
  // The search proper, with cells nearer an obstacle than THRESHOLD (m) blocked, but the target
  // and its cell only when nearer than TARGET_THRESHOLD; FIELD_, WINDOW_, SPEED_ and SCHEDULES_
  // are set. With REACHING_ONLY, nullopt unless the path reaches the target, and at once when
  // the target is blocked or a neighbour holds it (the whole search would show the same).
  std::optional<GuidePath> search_at(double threshold, double target_threshold,
                                     const Eigen::Vector3d& start, const Eigen::Vector3d& target,
                                     bool reaching_only);
  Node& touch(int64_t index);
  // A neighbour's positions at the schedule's steps, and the distance to keep from them.
  struct Schedule {
    std::vector<Eigen::Vector3d> positions;
    double required;
    Eigen::Vector3d min, max;  // the positions' bounds, grown by what blocks around them
  };
  bool in_window(const Eigen::Vector3i& cell) const;
  // Whether the node of the cell centred at CENTRE is open; evaluated on first asking.
  bool is_open(Node& node, const Eigen::Vector3d& centre) const;
  // The cell's node when the cell is inside the window and open, else null.
  Node* open_cell(const Eigen::Vector3i& cell);
  void schedule(const std::vector<PredictedNeighbour>& neighbours, const Eigen::Vector3d& start);
  // The schedules' step at path cost COST (m), before the clamp to a schedule's last.
  std::size_t step_at(double cost) const;
  // Whether S's neighbour is in the way at P at STEP.
  bool blocks(const Schedule& s, const Eigen::Vector3d& p, std::size_t step) const;
  // True when a neighbour is in the way at P, reached at path cost COST.
  bool neighbour_in_way(const Eigen::Vector3d& p, double cost) const;
  // True when at every path cost from EARLIEST (m) on some neighbour is in the way at P.
  bool neighbour_holds(const Eigen::Vector3d& p, double earliest) const;
  // The open cell nearest CELL within RADIUS cells that START has in sight; if none, the nearest
  // of all.
  std::optional<Eigen::Vector3i> nearest_open_cell(const Eigen::Vector3i& cell, int radius,
                                                   const Eigen::Vector3d& start);
  // Whether the straight way from CELL's centre to START enters no obstacle.
  bool in_sight_of(const Eigen::Vector3i& cell, const Eigen::Vector3d& start) const;
  // The length of unknown space along the straight segment A-B entered at path cost COST_AT_A,
  // or nullopt when it passes a blocked point.
  std::optional<double> unknown_along(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                      double cost_at_a) const;
  // POINTS with the path cost and the unknown length from the start at each.
  std::vector<Eigen::Vector3d> shortcut(const std::vector<Eigen::Vector3d>& points,
                                        const std::vector<double>& costs,
                                        const std::vector<double>& unknown) const;
  int64_t index_of(const Eigen::Vector3i& cell) const {
    return cell.x() + int64_t(window_.size.x()) * (cell.y() + int64_t(window_.size.y()) * cell.z());
  }
  Eigen::Vector3i cell_of(int64_t index) const;

  Clearances clearances_;
  GuidePathParams params_;
  // The search in progress.
  const DistanceField* field_ = nullptr;
  MapWindow window_;
  double threshold_ = 0;  // m, cells nearer an obstacle are blocked
  double speed_ = 1;
  double max_length_ = std::numeric_limits<double>::infinity();
  std::vector<Schedule> schedules_;
  uint32_t search_id_ = 0;
  std::vector<Node> nodes_;  // one per cell, kept between searches
};

}  // namespace mpcde::traj_optimizer
