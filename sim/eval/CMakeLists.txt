# Evaluation harnesses: each module in the loop with the simulated world (its cameras, forests
# and logs), for the tests that need the world, the benchmarks on its data, and the tools that
# score a module (`mpcde-tracker-eval`, `mpcde-detector-eval`, `mpcde-yaw-planner-eval`). Flight
# code in modules/ never includes from here (tests/layout_check.cmake).
add_subdirectory(depth_mapper)
add_subdirectory(detector)
add_subdirectory(tracker)
add_subdirectory(yaw_planner)
add_subdirectory(traj_optimizer)
add_subdirectory(px4_bridge)
