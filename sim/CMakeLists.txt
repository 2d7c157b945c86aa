# The simulated physical world: geometry and cameras (world/), quadrotor dynamics and control
# (dynamics/), and the simulator that runs scenarios over every drone's bus (core/).
add_subdirectory(world)
add_subdirectory(dynamics)
add_subdirectory(core)
