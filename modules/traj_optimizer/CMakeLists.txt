find_package(Ceres REQUIRED)

# The optimiser, pure: MINCO, the cost of Eq. 15, the guide-path front end and the planner that
# runs them. Ceres stays private to lbfgs.cpp.
add_library(mpcde_traj_optimizer_algo
  banded_lu.cpp minco.cpp environment.cpp trajectory_cost.cpp guide_path.cpp lbfgs.cpp
  trajectory_check.cpp braking.cpp trajectory_planner.cpp)
target_include_directories(mpcde_traj_optimizer_algo PUBLIC include)
target_link_libraries(mpcde_traj_optimizer_algo PUBLIC mpcde_trajectory mpcde_geometry Eigen3::Eigen
                      PRIVATE Ceres::ceres)

# The LCM shell, with thin adapters to the shared map and the neighbour predictions.
add_library(mpcde_traj_optimizer traj_optimizer_module.cpp local_map_field.cpp)
target_link_libraries(mpcde_traj_optimizer
  PUBLIC mpcde_traj_optimizer_algo mpcde_runtime mpcde_local_map mpcde_neighbour_prediction)

add_executable(mpcde-traj-optimizer main.cpp)
target_link_libraries(mpcde-traj-optimizer PRIVATE mpcde_traj_optimizer)

mpcde_add_test(traj_optimizer_test
  SOURCES minco_test.cpp trajectory_cost_test.cpp guide_path_test.cpp trajectory_planner_test.cpp
          traj_optimizer_module_test.cpp
  LIBS mpcde_traj_optimizer)
