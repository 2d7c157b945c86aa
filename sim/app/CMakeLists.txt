# The `mpcde` command: run a scenario (hosted or live), run a suite (batch), generate encounters,
# list the channels. It sits above the rest of sim/, the log tools and procman.
add_executable(mpcde mpcde_main.cpp batch.cpp live_launcher.cpp)
# mpcde_analysis: batch tables count encounters from the logs; mpcde_procman: run --live
# orders the deputies; mpcde_mcap: run --mcap.
target_link_libraries(mpcde PRIVATE mpcde_sim mpcde_analysis mpcde_procman mpcde_mcap)

mpcde_add_test(mpcde_cli_test SOURCES cli_test.cpp LIBS mpcde_lcmtypes nlohmann_json::nlohmann_json)
target_compile_definitions(mpcde_cli_test PRIVATE
  MPCDE_BIN="$<TARGET_FILE:mpcde>" MPCDE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
add_dependencies(mpcde_cli_test mpcde)
