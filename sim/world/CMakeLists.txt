# The simulated world: obstacle geometry (Box2D broad phase, exact double-precision answers),
# the seeded forest generator, depth and RGB cameras by ray casting, and the observed area S_obs.
find_package(box2d REQUIRED)

# The camera's texture coordinates, value noise and bytes, one source built per instruction set
# (mpcde/cpu_build; its test beside it, as it is the library's private header). It reads no
# floating-point exception flags: without them GCC vectorises its loops of selects (the atan2,
# the clamps), which it would not otherwise, and every value stays the same.
mpcde_add_cpu_builds(mpcde_sim_texture SOURCES src/texture_kernel.cpp)
foreach(build IN LISTS MPCDE_CPU_BUILDS)
  target_compile_options(mpcde_sim_texture_${build} PRIVATE -fno-trapping-math)
  target_link_libraries(mpcde_sim_texture_${build} PRIVATE mpcde_cpu_build)  # its header, for kernels_of
endforeach()

add_library(mpcde_sim_world
  ${mpcde_sim_texture_OBJECTS}
  src/camera.cpp
  src/forest.cpp
  src/observed_area.cpp
  src/prism_geometry.cpp
  src/world.cpp)
target_include_directories(mpcde_sim_world PUBLIC include PRIVATE src)
target_link_libraries(mpcde_sim_world PUBLIC Eigen3::Eigen mpcde_cpu_build PRIVATE box2d::box2d mpcde_geometry)
# The camera reads none either, and without them it is a little faster too (an RGB frame 1.93
# -> 1.89 ms, `sim_world_bench`). (-fno-math-errno is not for this library: it lets GCC rewrite
# observed_area.cpp's cos(atan(x)) as 1 / sqrt(x^2 + 1), which rounds otherwise.)
set_source_files_properties(src/camera.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

mpcde_add_test(sim_world_test
  SOURCES test/world_test.cpp test/forest_test.cpp test/camera_test.cpp test/observed_area_test.cpp
          src/texture_kernel_test.cpp
  LIBS mpcde_sim_world)

mpcde_add_benchmark(sim_world_bench SOURCES bench/world_bench.cpp LIBS mpcde_sim_world)
