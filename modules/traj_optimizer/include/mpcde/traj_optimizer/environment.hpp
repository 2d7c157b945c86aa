// What the optimiser knows of the world, as interfaces so that the library is testable alone: the
// static map as a distance field over a bounded window, the neighbours as predicted trajectories.
// Times are seconds on the planner's clock, t = 0 at the start of the trajectory being planned.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <functional>

namespace mpcde::traj_optimizer {

// The cell lattice the map is known on: the front end searches it.
struct MapWindow {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // m, minimum corner of cell (0, 0, 0)
  double resolution = 0.1;                           // m, cell edge
  Eigen::Vector3i size = Eigen::Vector3i::Zero();    // cells along x, y, z

  Eigen::Vector3d cell_center(const Eigen::Vector3i& cell) const {
    return origin + resolution * (cell.cast<double>() + Eigen::Vector3d::Constant(0.5));
  }
  Eigen::Vector3d max_corner() const { return origin + resolution * size.cast<double>(); }
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= origin.array()).all() && (p.array() < max_corner().array()).all();
  }
};

class DistanceField {
 public:
  virtual ~DistanceField() = default;
  // Signed Euclidean distance (m) from P to the nearest occupied space, negative inside, with
  // its gradient into GRADIENT when that is not null. Unknown space counts as free here: the
  // front end steers around it, the yaw planner keeps it observed ahead (paper Eq. 1).
  virtual double distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const = 0;
  // True where the map has never observed P (and outside the window).
  virtual bool is_unknown(const Eigen::Vector3d& p) const = 0;
  virtual MapWindow window() const = 0;
};

// The clearances the planner keeps, one home for the front end, the cost and the check.
struct Clearances {
  double obstacle = 0.4;  // m, least distance from the drone's centre to an obstacle
  // m: the penalties act this far outside each clearance (obstacles and neighbours), and the
  // front end blocks the cells this near a neighbour's clearance.
  double margin = 0.1;
  double ellipsoid_c = 4.0;  // the swarm metric E = diag(1, 1, 1/c) (paper reading R12)
};

// The distance |E^1/2 (a - b)| of paper Eq. 16 with E = diag(1, 1, 1/c): a neighbour's
// clearance reaches sqrt(c) times as far vertically, against the downwash of its rotors.
inline double ellipsoidal_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   double ellipsoid_c) {
  const Eigen::Vector3d d = a - b;
  return std::sqrt(d.x() * d.x() + d.y() * d.y() + d.z() * d.z() / ellipsoid_c);
}

// A neighbour's predicted trajectory and the clearance to keep from it (paper Eq. 16).
struct PredictedNeighbour {
  // Position (m) at planner time T (s), and its time derivative into VELOCITY when not null.
  std::function<Eigen::Vector3d(double t, Eigen::Vector3d* velocity)> position_at;
  double clearance = 0.7;  // m, C_s (1.2 C_s for a neighbour not seen for t_hold)

  // The tracker's prediction (paper Eq. 12): p + v (t - t_k), with t - t_k clamped to
  // [0, HORIZON] so that it is held beyond the horizon and never extrapolated backwards.
  static PredictedNeighbour constant_velocity(const Eigen::Vector3d& position,
                                              const Eigen::Vector3d& velocity, double t_k,
                                              double horizon, double clearance);
};

// The passing rule (not in the paper): NEIGHBOUR as the planner's front end and cost see it, its
// clearance widened by OFFSET (m) on the side on which OWN_VELOCITY (m/s, the drone's) would pass
// it with the neighbour on the drone's right: the keep-out ball moves OFFSET towards the left of
// the horizontal relative motion (own velocity less the neighbour's over its first second) and
// grows by OFFSET, so it still holds the true one. Two drones that both apply it see the same shifted geometry
// (the shift is antisymmetric in the pair), so both pass on the right. It scales down linearly
// below a relative speed of FULL_AT_SPEED (m/s): drones abreast at one speed are not moved.
PredictedNeighbour passing_on_the_right(const PredictedNeighbour& neighbour,
                                        const Eigen::Vector3d& own_velocity, double offset,
                                        double full_at_speed);

// A map seen through a geofence (the mission's box, [min, max] per axis): the distance is the
// nearer of the map's obstacles and the fence's faces, negative outside the box, so the front
// end, the cost and the check all keep the obstacle clearance from the fence as from a wall.
// Unknown space and the window are the map's. MAP must outlive this.
class GeofencedField : public DistanceField {
 public:
  GeofencedField(const DistanceField& map, const Eigen::Vector3d& min, const Eigen::Vector3d& max)
      : map_(map), min_(min), max_(max) {}
  double distance(const Eigen::Vector3d& p, Eigen::Vector3d* gradient) const override;
  bool is_unknown(const Eigen::Vector3d& p) const override { return map_.is_unknown(p); }
  MapWindow window() const override { return map_.window(); }
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= min_.array()).all() && (p.array() <= max_.array()).all();
  }

 private:
  const DistanceField& map_;
  Eigen::Vector3d min_, max_;
};

}  // namespace mpcde::traj_optimizer
