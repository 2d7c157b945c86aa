#include "mpcde/yaw_planner/yaw_planner_module.hpp"

#include "mpcde/runtime/module_main.hpp"

int main(int argc, char** argv) {
  return mpcde::module_main<mpcde::yaw_planner::YawPlannerModule>(
      argc, argv, "yaw_planner",
      "Plans the camera's yaw: exploring, observing neighbours or tracking the heading (Alg. 1).");
}
