# The instruction-set builds of code compiled once per x86-64 level (cpu_build.hpp) and the
# choice of the one that runs.
add_library(mpcde_cpu_build cpu_build.cpp baseline_libm.cpp)
target_include_directories(mpcde_cpu_build PUBLIC include)

# The mains of the test and benchmark programs (mpcde_add_test, mpcde_add_benchmark), which run on
# libm's baseline code as every program of the pipeline does (baseline_libm.hpp).
add_library(mpcde_test_main STATIC test_main.cpp)
target_link_libraries(mpcde_test_main PUBLIC mpcde_cpu_build GTest::gtest)
add_library(mpcde_bench_main STATIC bench_main.cpp)
target_link_libraries(mpcde_bench_main PUBLIC mpcde_cpu_build benchmark::benchmark)

mpcde_add_test(cpu_build_test SOURCES cpu_build_test.cpp LIBS mpcde_cpu_build)

# The builds and their flags. No fused multiply-adds in any: they would round differently from
# the baseline's separate multiply and add. (Not -mno-fma for AVX-512: clang takes it to switch
# AVX-512F off too; -ffp-contract=off alone keeps every multiply and add apart.) AVX-512's build
# takes DQ as well, which every AVX-512 CPU but the Xeon Phi has: its 64-bit multiply is most
# of what the camera's noise hashing costs (cpu_build.cpp checks for both).
set(MPCDE_CPU_BUILDS baseline avx2 avx512 CACHE INTERNAL "")
set(MPCDE_CPU_BUILD_FLAGS_baseline "" CACHE INTERNAL "")
set(MPCDE_CPU_BUILD_FLAGS_avx2 -mavx2 -mno-fma CACHE INTERNAL "")
set(MPCDE_CPU_BUILD_FLAGS_avx512 -mavx512f -mavx512dq CACHE INTERNAL "")

# mpcde_add_cpu_builds(NAME SOURCES ...): the sources compiled once per build, into
# object libraries NAME_<build> with MPCDE_CPU_BUILD=<build> defined (for the sources to name
# their entry points) and that build's flags; NAME_OBJECTS, in the caller's scope, lists the
# objects of all builds. The test cpu_build.NAME.shares_no_code checks that each object defines
# its Kernels table and nothing else another file could call (check_shared_code.sh).
function(mpcde_add_cpu_builds name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  set(objects)
  foreach(build IN LISTS MPCDE_CPU_BUILDS)
    add_library(${name}_${build} OBJECT ${ARG_SOURCES})
    target_compile_definitions(${name}_${build} PRIVATE MPCDE_CPU_BUILD=${build})
    target_compile_options(${name}_${build} PRIVATE ${MPCDE_CPU_BUILD_FLAGS_${build}} -ffp-contract=off)
    set_target_properties(${name}_${build} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    list(APPEND objects $<TARGET_OBJECTS:${name}_${build}>)
  endforeach()
  set(${name}_OBJECTS ${objects} PARENT_SCOPE)
  add_test(NAME cpu_build.${name}.shares_no_code
           COMMAND ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/check_shared_code.sh ${objects} COMMAND_EXPAND_LISTS)
endfunction()

add_executable(libm_battery libm_battery_main.cpp)
target_link_libraries(libm_battery PRIVATE mpcde_cpu_build)
set_target_properties(libm_battery PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
mpcde_add_test(baseline_libm_test SOURCES baseline_libm_test.cpp LIBS mpcde_cpu_build)
target_compile_definitions(baseline_libm_test PRIVATE LIBM_BATTERY="$<TARGET_FILE:libm_battery>")
add_dependencies(baseline_libm_test libm_battery)
