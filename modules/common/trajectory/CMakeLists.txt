# POLYNOMIAL_TRAJECTORY and SWARM_TRAJECTORY as a queryable trajectory: the optimiser writes it,
# the yaw planner and the flight bridge read it.
add_library(mpcde_trajectory polynomial_trajectory.cpp)
target_include_directories(mpcde_trajectory PUBLIC include)
target_link_libraries(mpcde_trajectory PUBLIC mpcde_runtime)

mpcde_add_test(trajectory_test SOURCES polynomial_trajectory_test.cpp LIBS mpcde_trajectory)
