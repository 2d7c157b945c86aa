#include "mpcde/traj_optimizer/traj_optimizer_module.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::traj_optimizer::TrajOptimizerModule>(
      argc, argv, "traj_optimizer",
      "Plans MINCO trajectories clear of obstacles and predicted neighbours (paper Sec. IV-C).");
}
