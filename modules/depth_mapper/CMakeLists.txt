# The depth mapper: depth images to a robot-centred occupancy window (log-odds, ray casting),
# published as LOCAL_MAP (the queryable map is mpcde_local_map, in modules/common/).
# PCL's voxel grid is the reference the voxel filter is tested against.
find_package(PCL 1.12 REQUIRED QUIET COMPONENTS common filters)

# The algorithm: back-projection, voxel filtering, the log-odds window.
add_library(mpcde_depth_mapper_algo mapper.cpp occupancy_window.cpp cloud_filter.cpp)
target_include_directories(mpcde_depth_mapper_algo PUBLIC include)
target_link_libraries(mpcde_depth_mapper_algo PUBLIC mpcde_local_map)

add_library(mpcde_depth_mapper depth_mapper_module.cpp)
target_link_libraries(mpcde_depth_mapper PUBLIC mpcde_depth_mapper_algo mpcde_runtime)

add_executable(mpcde-depth-mapper main.cpp)
target_link_libraries(mpcde-depth-mapper PRIVATE mpcde_depth_mapper)

mpcde_add_test(depth_mapper_test
  SOURCES occupancy_window_test.cpp cloud_filter_test.cpp mapper_test.cpp depth_mapper_module_test.cpp
  LIBS mpcde_depth_mapper ${PCL_LIBRARIES})
target_include_directories(depth_mapper_test SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
