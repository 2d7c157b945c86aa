// The cost of paper Eq. 15 over MINCO's free variables, with its exact gradient: control effort
// (jerk energy), total time, and time integrals of penalties on speed, acceleration, obstacle
// clearance (ESDF) and swarm clearance (Eq. 16, ellipsoidal metric), each sampled along every
// piece and carried back to waypoints and durations through MINCO's adjoint.
#pragma once

#include "mpcde/traj_optimizer/environment.hpp"
#include "mpcde/traj_optimizer/minco.hpp"

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace mpcde::traj_optimizer {

struct CostWeights {
  double energy = 1.0;        // w_c, on the jerk energy (m^2/s^5)
  double time = 20.0;         // w_t, per second of total duration
  double velocity = 1e4;      // on the time integral of max(|v|^2 - v_max^2, 0)^3
  double acceleration = 1e4;  // on the time integral of max(|a|^2 - a_max^2, 0)^3
  double obstacle = 1e6;      // on the time integral of max(d_o - d(p), 0)^3
  double swarm = 1e6;         // w_s, on the time integral of max(d_s^2 - |E^1/2 (p - p_i)|^2, 0)^3
  // Not in the paper: on the time integral of g max(d_c^2 - |E^1/2 (p - p_i)|^2, 0)^3, a weak
  // push away from neighbours nearer than the comfort distance d_c, g in [0, 1] by the
  // neighbour's bearing from the direction of flight (CostParams).
  double comfort = 20.0;
};

// Where the comfort term acts: nowhere within FROM_DEG of the direction of flight, in full
// beyond TO_DEG, fading in between (horizontal bearings). The defaults: half the camera's 85 deg
// (always in view), and that with the yaw planner's 30 deg glance on top (never in view).
struct ComfortBearings {
  double from_deg = 45;
  double to_deg = 75;
};

struct CostParams {
  CostWeights weights;
  double max_velocity = 1.0;       // m/s
  double max_acceleration = 2.0;   // m/s^2
  // d_o = obstacle + margin: the ESDF value below which the obstacle penalty acts; the swarm
  // penalty acts below each neighbour's clearance + margin, in the metric of ellipsoid_c.
  Clearances clearances;
  // m, d_c: the comfort term acts on neighbours nearer than this (in the metric of ellipsoid_c),
  // and only on those beside or behind the direction of flight; 0: none.
  double comfort_distance = 0;
  ComfortBearings comfort_bearings;
  int samples_per_piece = 8;       // trapezoidal intervals per piece
};

// Each term's share of the last evaluated cost (weights applied).
struct CostBreakdown {
  double energy = 0, time = 0, velocity = 0, acceleration = 0, obstacle = 0, swarm = 0, comfort = 0;
  double total() const { return energy + time + velocity + acceleration + obstacle + swarm + comfort; }
};

class TrajectoryCost {
 public:
  // FIELD is referenced, not copied: it must outlive the cost.
  TrajectoryCost(const BoundaryState& head, const BoundaryState& tail, int pieces,
                 const DistanceField& field, std::vector<PredictedNeighbour> neighbours,
                 const CostParams& params);

  // The variables x: the inner waypoints (x, y, z of each), then tau of every piece.
  int num_variables() const { return 3 * (pieces_ - 1) + pieces_; }
  Eigen::VectorXd pack(const Eigen::Matrix3Xd& inner_points, const Eigen::VectorXd& durations) const;
  void unpack(const double* x, Eigen::Matrix3Xd& inner_points, Eigen::VectorXd& durations) const;

  // The cost at X, and its gradient into GRADIENT (num_variables()) when that is not null.
  double evaluate(const double* x, double* gradient);
  // The trajectory and the cost's terms at the last evaluate().
  const Minco& minco() const { return minco_; }
  const CostBreakdown& breakdown() const { return breakdown_; }

 private:
  struct SampleGradient {
    Eigen::Vector3d position, velocity, acceleration;
    double time;  // with respect to the sample's time on the planner's clock
  };
  // The penalties at one sample (weighted, not yet by the quadrature) into TERMS, the gradient
  // of their sum into GRADIENT.
  void penalty(const Eigen::Vector3d& p, const Eigen::Vector3d& v, const Eigen::Vector3d& a,
               double t, CostBreakdown& terms, SampleGradient& gradient) const;

  int pieces_;
  const DistanceField& field_;
  std::vector<PredictedNeighbour> neighbours_;
  CostParams params_;
  double comfort_cos_in_, comfort_cos_out_;  // of the comfort bearings, once, not per sample
  Minco minco_;
  CostBreakdown breakdown_;
  // Workspace reused across evaluations.
  Eigen::Matrix3Xd inner_points_, grad_inner_points_;
  Eigen::VectorXd durations_, grad_durations_;
  Eigen::MatrixX3d grad_coefficients_;
};

}  // namespace mpcde::traj_optimizer
