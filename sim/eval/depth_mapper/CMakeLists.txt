# A scripted forest flight with the simulator's depth camera: the mapper against the world's
# truth, the round trip of its map, the benchmark's frames.
add_library(mpcde_depth_mapper_forest_flight forest_flight.cpp)
target_include_directories(mpcde_depth_mapper_forest_flight PUBLIC include)
target_link_libraries(mpcde_depth_mapper_forest_flight
  PUBLIC mpcde_depth_mapper_algo mpcde_sim_world mpcde_lcmtypes PRIVATE mpcde_runtime)

mpcde_add_test(depth_mapper_world_test
  SOURCES forest_mapping_test.cpp depth_mapper_round_trip_test.cpp
  LIBS mpcde_depth_mapper mpcde_depth_mapper_forest_flight)

mpcde_add_benchmark(depth_mapper_bench
  SOURCES depth_mapper_bench.cpp
  LIBS mpcde_depth_mapper_forest_flight)
