# One folder per module: a pure algorithm library, a thin LCM shell, a process main, a README.
# runtime/ is the library every module and the simulator link; common/ holds the readers of the
# messages several modules share (trajectory, local map, neighbour prediction) and geometry.
add_subdirectory(runtime)
add_subdirectory(common)
add_subdirectory(traj_optimizer)
add_subdirectory(flight_bridge)
add_subdirectory(px4_bridge)
add_subdirectory(scripted_pilot)
add_subdirectory(tracker)
add_subdirectory(detector)
add_subdirectory(depth_mapper)
add_subdirectory(yaw_planner)
