#include "mpcde/traj_optimizer/trajectory_cost.hpp"

#include "mpcde/traj_optimizer/duration_map.hpp"

namespace mpcde::traj_optimizer {
namespace {

constexpr int kN = Minco::kCoefficients;

// max(x, 0)^3 and its derivative 3 max(x, 0)^2: C2, so L-BFGS sees a smooth cost.
struct CubicPenalty {
  double value, slope;
};
CubicPenalty cubic(double violation) {
  return {violation * violation * violation, 3 * violation * violation};
}

// The comfort term's weight by where the neighbour is: 0 where the bearing's cosine from the
// direction of flight V is at least C_IN, 1 at most C_OUT, a smoothstep between;
// horizontal bearings, TO_NEIGHBOUR = p_i - p. With its derivatives in p, v and t.
struct BearingGate {
  double value = 1;
  Eigen::Vector3d d_position = Eigen::Vector3d::Zero(), d_velocity = Eigen::Vector3d::Zero();
  double d_time = 0;
};
BearingGate bearing_gate(const Eigen::Vector3d& v, const Eigen::Vector3d& to_neighbour,
                         const Eigen::Vector3d& neighbour_velocity, double c_in, double c_out) {
  // Regularised so that the gate is smooth at rest (the cosine is 0 there: every neighbour is as
  // if at 90 deg from a drone that hovers) and with the neighbour on top of the drone.
  constexpr double kSpeedFloor = 0.1, kDistanceFloor = 0.01;  // m/s, m
  const Eigen::Vector2d vh = v.head<2>(), qh = to_neighbour.head<2>();
  const double a = std::sqrt(vh.squaredNorm() + kSpeedFloor * kSpeedFloor);
  const double b = std::sqrt(qh.squaredNorm() + kDistanceFloor * kDistanceFloor);
  const double cosine = vh.dot(qh) / (a * b);
  BearingGate gate;
  if (cosine <= c_out) return gate;
  if (cosine >= c_in) {
    gate.value = 0;
    return gate;
  }
  const double u = (c_in - cosine) / (c_in - c_out);
  gate.value = u * u * (3 - 2 * u);
  const double d_cosine = -6 * u * (1 - u) / (c_in - c_out);
  const Eigen::Vector2d dc_dq = vh / (a * b) - cosine * qh / (b * b);
  const Eigen::Vector2d dc_dv = qh / (a * b) - cosine * vh / (a * a);
  gate.d_position.head<2>() = -d_cosine * dc_dq;  // to_neighbour = p_i(t) - p
  gate.d_velocity.head<2>() = d_cosine * dc_dv;
  gate.d_time = d_cosine * dc_dq.dot(neighbour_velocity.head<2>());
  return gate;
}

}  // namespace

TrajectoryCost::TrajectoryCost(const BoundaryState& head, const BoundaryState& tail, int pieces,
                               const DistanceField& field,
                               std::vector<PredictedNeighbour> neighbours,
                               const CostParams& params)
    : pieces_(pieces), field_(field), neighbours_(std::move(neighbours)), params_(params),
      comfort_cos_in_(std::cos(params.comfort_bearings.from_deg * M_PI / 180)),
      comfort_cos_out_(std::cos(params.comfort_bearings.to_deg * M_PI / 180)) {
  minco_.set_boundary(head, tail, pieces);
}

Eigen::VectorXd TrajectoryCost::pack(const Eigen::Matrix3Xd& inner_points,
                                     const Eigen::VectorXd& durations) const {
  Eigen::VectorXd x(num_variables());
  x.head(3 * (pieces_ - 1)) = inner_points.reshaped();
  for (int k = 0; k < pieces_; ++k) x(3 * (pieces_ - 1) + k) = tau_of(durations(k));
  return x;
}

void TrajectoryCost::unpack(const double* x, Eigen::Matrix3Xd& inner_points,
                            Eigen::VectorXd& durations) const {
  inner_points = Eigen::Map<const Eigen::Matrix3Xd>(x, 3, pieces_ - 1);
  durations.resize(pieces_);
  for (int k = 0; k < pieces_; ++k) durations(k) = duration_of(x[3 * (pieces_ - 1) + k]);
}

void TrajectoryCost::penalty(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                             const Eigen::Vector3d& a, double t, CostBreakdown& terms,
                             SampleGradient& g) const {
  const CostWeights& w = params_.weights;
  terms = {};
  g.position.setZero();
  g.velocity.setZero();
  g.acceleration.setZero();
  g.time = 0;

  const double v_excess = v.squaredNorm() - params_.max_velocity * params_.max_velocity;
  if (v_excess > 0) {
    const CubicPenalty c = cubic(v_excess);
    terms.velocity = w.velocity * c.value;
    g.velocity += w.velocity * c.slope * 2 * v;
  }
  const double a_excess = a.squaredNorm() - params_.max_acceleration * params_.max_acceleration;
  if (a_excess > 0) {
    const CubicPenalty c = cubic(a_excess);
    terms.acceleration = w.acceleration * c.value;
    g.acceleration += w.acceleration * c.slope * 2 * a;
  }

  Eigen::Vector3d distance_gradient;
  const double obstacle_violation = params_.clearances.obstacle + params_.clearances.margin - field_.distance(p, &distance_gradient);
  if (obstacle_violation > 0) {
    const CubicPenalty c = cubic(obstacle_violation);
    terms.obstacle = w.obstacle * c.value;
    g.position -= w.obstacle * c.slope * distance_gradient;
  }

  const Eigen::Vector3d metric(1, 1, 1 / params_.clearances.ellipsoid_c);
  for (const PredictedNeighbour& neighbour : neighbours_) {
    Eigen::Vector3d neighbour_velocity;
    const Eigen::Vector3d offset = p - neighbour.position_at(t, &neighbour_velocity);
    const Eigen::Vector3d scaled = metric.cwiseProduct(offset);
    const double reach = neighbour.clearance + params_.clearances.margin;
    const double squared = offset.dot(scaled);
    // Both terms are GATE max(r^2 - |E^1/2 offset|^2, 0)^3, with the neighbour moving with time:
    // d offset / dt = -v_neighbour.
    const auto push = [&](double r, double weight, double& term, const BearingGate& gate) {
      const double violation = r * r - squared;
      if (violation <= 0 || gate.value == 0) return;
      const CubicPenalty c = cubic(violation);
      term += weight * gate.value * c.value;
      const Eigen::Vector3d d_position = -weight * gate.value * c.slope * 2 * scaled;
      g.position += d_position + weight * c.value * gate.d_position;
      g.velocity += weight * c.value * gate.d_velocity;
      g.time += -d_position.dot(neighbour_velocity) + weight * c.value * gate.d_time;
    };
    push(reach, w.swarm, terms.swarm, BearingGate{});
    if (params_.comfort_distance > 0) {
      push(params_.comfort_distance, w.comfort, terms.comfort,
           bearing_gate(v, -offset, neighbour_velocity, comfort_cos_in_, comfort_cos_out_));
    }
  }
}

double TrajectoryCost::evaluate(const double* x, double* gradient) {
  const CostWeights& w = params_.weights;
  unpack(x, inner_points_, durations_);
  minco_.generate(inner_points_, durations_);
  const Eigen::MatrixX3d& c = minco_.coefficients();

  breakdown_ = {};
  breakdown_.energy = w.energy * minco_.jerk_energy();
  breakdown_.time = w.time * durations_.sum();
  grad_coefficients_.setZero(kN * pieces_, 3);
  grad_durations_.setConstant(pieces_, w.time);
  minco_.add_jerk_energy_gradient(w.energy, grad_coefficients_, grad_durations_);

  // Each sample's time is the sum of the earlier durations plus s T_k: what moves a sample in
  // time is added to its own piece here and to every earlier piece after the loop.
  Eigen::VectorXd time_gradient_of_piece = Eigen::VectorXd::Zero(pieces_);
  const int intervals = params_.samples_per_piece;
  double piece_start = 0;
  double b0[kN], b1[kN], b2[kN], b3[kN];
  CostBreakdown terms;
  SampleGradient g;
  for (int k = 0; k < pieces_; ++k) {
    const double duration = durations_(k);
    const double step = duration / intervals;
    const auto ck = c.middleRows<kN>(kN * k);
    for (int j = 0; j <= intervals; ++j) {
      const double s = double(j) / intervals;
      const double t = s * duration;
      quintic_basis(0, t, b0);
      quintic_basis(1, t, b1);
      quintic_basis(2, t, b2);
      using Row = Eigen::Map<const Eigen::Matrix<double, 1, kN>>;
      const Eigen::Vector3d p = (Row(b0) * ck).transpose();
      const Eigen::Vector3d v = (Row(b1) * ck).transpose();
      const Eigen::Vector3d a = (Row(b2) * ck).transpose();
      penalty(p, v, a, piece_start + t, terms, g);
      const double value = terms.total();
      if (value == 0) continue;  // every partial derivative vanishes with it
      const double quadrature = (j == 0 || j == intervals ? 0.5 : 1.0) * step;
      breakdown_.velocity += quadrature * terms.velocity;
      breakdown_.acceleration += quadrature * terms.acceleration;
      breakdown_.obstacle += quadrature * terms.obstacle;
      breakdown_.swarm += quadrature * terms.swarm;
      breakdown_.comfort += quadrature * terms.comfort;
      if (!gradient) continue;
      quintic_basis(3, t, b3);
      const Eigen::Vector3d jerk = (Row(b3) * ck).transpose();
      grad_coefficients_.middleRows<kN>(kN * k) +=
          quadrature * (Row(b0).transpose() * g.position.transpose() +
                        Row(b1).transpose() * g.velocity.transpose() +
                        Row(b2).transpose() * g.acceleration.transpose());
      // d/dT_k of quadrature * value, the sample sitting at t = s T_k.
      const double rate = g.position.dot(v) + g.velocity.dot(a) + g.acceleration.dot(jerk) + g.time;
      grad_durations_(k) += quadrature / duration * value + quadrature * s * rate;
      time_gradient_of_piece(k) += quadrature * g.time;
    }
    piece_start += duration;
  }
  if (gradient) {
    double later = 0;
    for (int k = pieces_ - 1; k >= 0; --k) {
      grad_durations_(k) += later;
      later += time_gradient_of_piece(k);
    }
    minco_.propagate_gradient(grad_coefficients_, grad_durations_, grad_inner_points_);
    Eigen::Map<Eigen::VectorXd> out(gradient, num_variables());
    out.head(3 * (pieces_ - 1)) = grad_inner_points_.reshaped();
    for (int k = 0; k < pieces_; ++k) {
      out(3 * (pieces_ - 1) + k) =
          grad_durations_(k) * duration_derivative(x[3 * (pieces_ - 1) + k]);
    }
  }
  return breakdown_.total();
}

}  // namespace mpcde::traj_optimizer
