# mpcde_add_test(NAME SOURCES... LIBS ...): a GoogleTest executable registered with ctest.
function(mpcde_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} mpcde_test_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/include)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  # Prefixed with the executable, so that `ctest -R <executable>` selects one suite.
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# mpcde_add_benchmark(NAME SOURCES... LIBS ...): a Google Benchmark executable (not a test).
function(mpcde_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} mpcde_bench_main)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endfunction()
