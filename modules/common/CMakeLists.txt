# Readers of the messages that several modules share: each consumer links these instead of
# reaching into the folder of the module that produces the data.
add_subdirectory(cpu_build)
add_subdirectory(geometry)
add_subdirectory(trajectory)
add_subdirectory(setpoint)
add_subdirectory(mavlink)
add_subdirectory(local_map)
add_subdirectory(neighbour_prediction)
