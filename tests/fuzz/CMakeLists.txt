# libFuzzer harnesses, built only in a clang build with -DMPCDE_FUZZ=ON (tools/mpcde fuzz makes
# one and runs them): every module through its own subscriptions, every message type's decoder,
# procman's orders and statuses. Target `mpcde_fuzzers` builds them all.

set(fuzzers "")
function(mpcde_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;DEFINITIONS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ${ARG_DEFINITIONS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
  set(fuzzers ${fuzzers} ${name} PARENT_SCOPE)
endfunction()

mpcde_add_fuzzer(fuzz_decode SOURCES decode_fuzzer.cpp LIBS mpcde_runtime)
mpcde_add_fuzzer(fuzz_procman SOURCES procman_fuzzer.cpp LIBS mpcde_procman)

# module, its library, its header, its class[, parameter overrides (YAML)]
set(modules
  "depth_mapper|mpcde_depth_mapper|depth_mapper.hpp|mpcde::depth_mapper::DepthMapper|{}"
  "detector|mpcde_detector|detector.hpp|mpcde::detector::Detector|{}"
  "tracker|mpcde_tracker|tracker_module.hpp|mpcde::tracker::TrackerModule|{}"
  "yaw_planner|mpcde_yaw_planner|yaw_planner_module.hpp|mpcde::yaw_planner::YawPlannerModule|{}"
  "traj_optimizer|mpcde_traj_optimizer|traj_optimizer.hpp|mpcde::traj_optimizer::TrajOptimizer|{}"
  "traj_optimizer_shared|mpcde_traj_optimizer|traj_optimizer.hpp|mpcde::traj_optimizer::TrajOptimizer|{neighbour_source: shared}"
  "flight_bridge|mpcde_flight_bridge|flight_bridge.hpp|mpcde::flight_bridge::FlightBridge|{}"
  "scripted_pilot|mpcde_scripted_pilot|scripted_pilot.hpp|mpcde::scripted_pilot::ScriptedPilot|{}")
foreach(row ${modules})
  string(REPLACE "|" ";" fields "${row}")
  list(GET fields 0 harness)
  list(GET fields 1 library)
  list(GET fields 2 header)
  list(GET fields 3 class)
  list(GET fields 4 overrides)
  string(REGEX REPLACE "_shared$" "" module ${harness})
  mpcde_add_fuzzer(fuzz_${harness} SOURCES module_fuzzer.cpp LIBS ${library}
    DEFINITIONS MPCDE_FUZZ_MODULE_HEADER="${header}" MPCDE_FUZZ_MODULE_CLASS=${class}
                MPCDE_FUZZ_MODULE_NAME="${module}" MPCDE_FUZZ_MODULE_PARAMS="${overrides}")
endforeach()

add_custom_target(mpcde_fuzzers DEPENDS ${fuzzers})
