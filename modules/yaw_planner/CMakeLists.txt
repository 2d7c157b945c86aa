# The yaw planner (paper Sec. IV-A, Alg. 1): the safety margin, the mode switch, the yaw lattice
# with its coverage and visibility rewards (pure), the LCM shell, the process. The planner
# in the loop with the simulator's camera is in sim/eval/yaw_planner/.
add_library(mpcde_yaw_planner_algo
  yaw_math.cpp safety_margin.cpp mode_switch.cpp yaw_lattice.cpp coverage.cpp visibility.cpp
  bearing_watch.cpp yaw_planner.cpp)
target_include_directories(mpcde_yaw_planner_algo PUBLIC include)
target_link_libraries(mpcde_yaw_planner_algo
  PUBLIC mpcde_local_map mpcde_neighbour_prediction mpcde_trajectory mpcde_geometry)

add_library(mpcde_yaw_planner yaw_planner_module.cpp)
target_link_libraries(mpcde_yaw_planner PUBLIC mpcde_yaw_planner_algo mpcde_runtime)

add_executable(mpcde-yaw-planner main.cpp)
target_link_libraries(mpcde-yaw-planner PRIVATE mpcde_yaw_planner)

mpcde_add_test(yaw_planner_test
  SOURCES safety_margin_test.cpp mode_switch_test.cpp yaw_lattice_test.cpp coverage_test.cpp
          bearing_watch_test.cpp
          visibility_test.cpp yaw_planner_test.cpp yaw_planner_module_test.cpp
  LIBS mpcde_yaw_planner)

mpcde_add_benchmark(yaw_planner_bench SOURCES yaw_planner_bench.cpp LIBS mpcde_yaw_planner_algo)
