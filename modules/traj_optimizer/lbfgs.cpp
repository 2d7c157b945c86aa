#include "mpcde/traj_optimizer/lbfgs.hpp"

#include <ceres/ceres.h>

#include <cmath>

namespace mpcde::traj_optimizer {
namespace {

class ObjectiveFunction : public ceres::FirstOrderFunction {
 public:
  ObjectiveFunction(const Objective& objective, int size) : objective_(objective), size_(size) {}
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    *cost = objective_(x, gradient);
    // A non-finite value is a failed step to Ceres, which then shortens it.
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return size_; }

 private:
  const Objective& objective_;
  int size_;
};

}  // namespace

LbfgsReport minimise_lbfgs(const Objective& objective, Eigen::VectorXd& x,
                           const LbfgsOptions& options) {
  ceres::GradientProblem problem(new ObjectiveFunction(objective, int(x.size())));
  ceres::GradientProblemSolver::Options solver_options;
  solver_options.line_search_direction_type = ceres::LBFGS;
  solver_options.max_lbfgs_rank = options.memory;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.logging_type = ceres::SILENT;
  ceres::GradientProblemSolver::Summary summary;
  ceres::Solve(solver_options, problem, x.data(), &summary);
  // Ceres counts evaluations of the value alone and of value and gradient apart.
  return LbfgsReport{int(summary.iterations.size()),
                     summary.num_cost_evaluations + summary.num_gradient_evaluations};
}

}  // namespace mpcde::traj_optimizer
