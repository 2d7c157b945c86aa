# The trajectory representation shared by the optimiser, the yaw planner and the flight bridge.
add_library(mpcde_trajectory polynomial_trajectory.cpp)
target_include_directories(mpcde_trajectory PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mpcde_trajectory PUBLIC mpcde_runtime)

mpcde_add_test(trajectory_test SOURCES polynomial_trajectory_test.cpp LIBS mpcde_trajectory)
