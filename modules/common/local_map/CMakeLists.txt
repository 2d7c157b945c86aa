# LOCAL_MAP as a queryable map (no PCL): its grid and its distance fields. The depth mapper
# fills it; the yaw planner and the optimiser rebuild it from the message.
add_library(mpcde_local_map local_map.cpp distance_transform.cpp)
target_include_directories(mpcde_local_map PUBLIC include)
target_link_libraries(mpcde_local_map PUBLIC mpcde_runtime mpcde_cpu_build Eigen3::Eigen)
# Nothing here reads errno or floating-point exception flags; without them GCC vectorises the
# distance fields' square roots and float selects (values are unchanged).
target_compile_options(mpcde_local_map PRIVATE -fno-math-errno -fno-trapping-math)

mpcde_add_test(local_map_test SOURCES distance_transform_test.cpp local_map_test.cpp
               LIBS mpcde_local_map)
