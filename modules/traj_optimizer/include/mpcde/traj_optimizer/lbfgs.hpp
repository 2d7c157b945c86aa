// L-BFGS minimisation of a smooth unconstrained function, by Ceres' GradientProblemSolver. The
// only place that includes Ceres: the rest of the module sees this interface.
#pragma once

#include <Eigen/Core>

#include <functional>

namespace mpcde::traj_optimizer {

// The value at X and, when GRADIENT is not null, the gradient into it.
using Objective = std::function<double(const double* x, double* gradient)>;

struct LbfgsOptions {
  int max_iterations = 200;
  double function_tolerance = 1e-4;  // stop when |delta f| / f falls below
  int memory = 8;                    // correction pairs kept
};

struct LbfgsReport {
  int iterations = 0;
  int evaluations = 0;  // of the objective, with or without its gradient
};

// Minimises OBJECTIVE from X, which holds the best point found on return.
LbfgsReport minimise_lbfgs(const Objective& objective, Eigen::VectorXd& x,
                           const LbfgsOptions& options);

}  // namespace mpcde::traj_optimizer
