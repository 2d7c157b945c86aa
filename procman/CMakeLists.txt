# procman, after libbot2's: a deputy per drone runs and respawns that drone's processes and
# reports them; the mpcde-procman CLI shows their state and sends start/stop/restart/exit orders.
# The library holds the logic without system calls on children, so tests can drive it in-process,
# and the one way of starting a child process (child_process.hpp), which the mpcde command uses too.
add_library(mpcde_procman
  src/backoff.cpp
  src/child_process.cpp
  src/command_log.cpp
  src/deputy_config.cpp
  src/proc_usage.cpp
  src/process_table.cpp
  src/status_table.cpp)
target_include_directories(mpcde_procman PUBLIC include)
target_link_libraries(mpcde_procman PUBLIC mpcde_runtime)

add_executable(mpcde-deputy src/deputy_main.cpp src/deputy.cpp)
target_link_libraries(mpcde-deputy PRIVATE mpcde_procman)

add_executable(mpcde-procman src/procman_main.cpp)
target_link_libraries(mpcde-procman PRIVATE mpcde_procman)

mpcde_add_test(procman_test
  SOURCES test/backoff_test.cpp test/child_process_test.cpp test/command_log_test.cpp test/deputy_config_test.cpp
          test/proc_usage_test.cpp test/process_table_test.cpp test/status_table_test.cpp
  LIBS mpcde_procman)
target_compile_definitions(procman_test PRIVATE MPCDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Runs the real binaries, each test on a udpm port of its own (7940-7949).
mpcde_add_test(procman_deputy_test
  SOURCES test/deputy_test.cpp test/deputy_harness.cpp
  LIBS mpcde_procman)
target_compile_definitions(procman_deputy_test PRIVATE
  DEPUTY_BIN="$<TARGET_FILE:mpcde-deputy>" PROCMAN_BIN="$<TARGET_FILE:mpcde-procman>")
add_dependencies(procman_deputy_test mpcde-deputy mpcde-procman)
