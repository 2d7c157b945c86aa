# The depth mapper: depth images to a robot-centred occupancy window (log-odds, ray casting) and
# the shared queryable map (ESDFs) that every consumer of LOCAL_MAP rebuilds.
find_package(PCL 1.12 REQUIRED QUIET COMPONENTS common filters)

# The map every consumer of LOCAL_MAP links (no PCL): LocalMap, its grid and distance fields.
add_library(mpcde_local_map local_map.cpp distance_transform.cpp)
target_include_directories(mpcde_local_map PUBLIC include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mpcde_local_map PUBLIC mpcde_runtime Eigen3::Eigen)
# Nothing here reads errno or floating-point exception flags; without them GCC vectorises the
# distance fields' square roots and float selects (values are unchanged).
target_compile_options(mpcde_local_map PRIVATE -fno-math-errno -fno-trapping-math)

# The algorithm: back-projection, filtering (PCL, in cloud_filter.cpp only), the log-odds window.
add_library(mpcde_depth_mapper_algo mapper.cpp occupancy_window.cpp cloud_filter.cpp)
target_include_directories(mpcde_depth_mapper_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(mpcde_depth_mapper_algo SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(mpcde_depth_mapper_algo PUBLIC mpcde_local_map PRIVATE ${PCL_LIBRARIES})

add_library(mpcde_depth_mapper depth_mapper.cpp)
target_link_libraries(mpcde_depth_mapper PUBLIC mpcde_depth_mapper_algo mpcde_runtime)

add_executable(mpcde-depth-mapper main.cpp)
target_link_libraries(mpcde-depth-mapper PRIVATE mpcde_depth_mapper)

# A scripted forest flight with the simulator's camera, for tests and benchmarks.
add_library(mpcde_depth_mapper_forest_flight forest_flight.cpp)
target_link_libraries(mpcde_depth_mapper_forest_flight
  PUBLIC mpcde_depth_mapper_algo mpcde_sim_world mpcde_lcmtypes PRIVATE mpcde_runtime)

mpcde_add_test(depth_mapper_test
  SOURCES distance_transform_test.cpp local_map_test.cpp occupancy_window_test.cpp
          cloud_filter_test.cpp mapper_test.cpp depth_mapper_test.cpp forest_mapping_test.cpp
  LIBS mpcde_depth_mapper mpcde_depth_mapper_forest_flight)

mpcde_add_benchmark(depth_mapper_bench
  SOURCES depth_mapper_bench.cpp
  LIBS mpcde_depth_mapper_forest_flight)
