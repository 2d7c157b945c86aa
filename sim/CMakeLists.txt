# The simulated physical world: geometry and cameras (world/), quadrotor dynamics and control
# (dynamics/), the simulator that runs scenarios over every drone's bus (core/), and the
# evaluation harnesses (eval/).
add_subdirectory(world)
add_subdirectory(dynamics)
add_subdirectory(core)
# Each module in the loop with the world, scored (eval/).
add_subdirectory(eval)
