#include "traj_optimizer.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::traj_optimizer::TrajOptimizer>(
      argc, argv, "traj_optimizer",
      "Plans MINCO trajectories clear of obstacles and predicted neighbours (paper Sec. IV-C).");
}
