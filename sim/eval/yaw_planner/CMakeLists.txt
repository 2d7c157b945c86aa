# The planner in the loop with the simulator's camera and the depth mapper: for the tests and
# the evaluation that prints S_obs per planner.
add_library(mpcde_yaw_planner_flight corridor_flight.cpp)
target_include_directories(mpcde_yaw_planner_flight PUBLIC include)
target_link_libraries(mpcde_yaw_planner_flight
  PUBLIC mpcde_yaw_planner_algo mpcde_sim_world PRIVATE mpcde_depth_mapper_algo mpcde_runtime)

add_executable(mpcde-yaw-planner-eval yaw_planner_eval.cpp)
target_link_libraries(mpcde-yaw-planner-eval PRIVATE mpcde_yaw_planner_flight)

mpcde_add_test(yaw_planner_world_test SOURCES corridor_flight_test.cpp LIBS mpcde_yaw_planner_flight)
