# The simulated physical world: geometry and cameras (world/), quadrotor dynamics and control
# (dynamics/), the simulator that runs scenarios over every drone's bus (core/), the
# evaluation harnesses (eval/) and the `mpcde` command (app/).
add_subdirectory(world)
add_subdirectory(dynamics)
add_subdirectory(core)
# Each module in the loop with the world, scored (eval/).
add_subdirectory(eval)
# The `mpcde` command (app/): it runs the simulator and links the log tools and procman, so it
# sits above core/ and eval/, which never include it.
add_subdirectory(app)
