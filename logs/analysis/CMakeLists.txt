# Run analysis: CSV tables from a run folder (result.json + run.lcmlog), S_obs recomputed from the
# truth, and the matplotlib scripts that draw them (`mpcde-log analyze | video | bars`).
add_library(mpcde_analysis src/run_analysis.cpp src/plot_scripts.cpp src/path_deviation.cpp)
target_include_directories(mpcde_analysis PUBLIC include PRIVATE src)
target_link_libraries(mpcde_analysis
  PUBLIC mpcde_logs
  PRIVATE mpcde_sim mpcde_neighbour_prediction mpcde_lcmtypes nlohmann_json::nlohmann_json)
# The scripts run from the source tree: they are edited and rerun without a rebuild.
target_compile_definitions(mpcde_analysis PRIVATE MPCDE_ANALYSIS_SCRIPT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

mpcde_add_test(analysis_test SOURCES test/analysis_test.cpp LIBS mpcde_lcmtypes nlohmann_json::nlohmann_json)
target_compile_definitions(analysis_test PRIVATE
  MPCDE_LOG_BIN="$<TARGET_FILE:mpcde-log>" MPCDE_BIN="$<TARGET_FILE:mpcde>"
  MPCDE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
add_dependencies(analysis_test mpcde-log mpcde)

mpcde_add_test(path_deviation_test SOURCES test/path_deviation_test.cpp LIBS mpcde_analysis)
