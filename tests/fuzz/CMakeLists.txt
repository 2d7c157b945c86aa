# libFuzzer harnesses, built only in a clang build with -DMPCDE_FUZZ=ON (tools/mpcde fuzz makes
# one and runs them): every module through its own subscriptions, every message type's decoder,
# the direct bus reading's datagram parser,
# procman's orders and statuses, the detector's model reader and engine, the PX4 bridge with the
# simulator's MAVLink test vehicle. Target `mpcde_fuzzers`
# builds them all.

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
mpcde_add_fuzzer(fuzz_lcm_wire SOURCES lcm_wire_fuzzer.cpp LIBS mpcde_runtime)
mpcde_add_fuzzer(fuzz_procman SOURCES procman_fuzzer.cpp LIBS mpcde_procman)
mpcde_add_fuzzer(fuzz_onnx_model SOURCES onnx_model_fuzzer.cpp LIBS mpcde_detector_test_models mpcde_runtime)
mpcde_add_fuzzer(fuzz_px4_bridge SOURCES px4_bridge_fuzzer.cpp LIBS mpcde_px4_bridge mpcde_sim_dynamics)

# Each module's shell is mpcde/<module>/<module>_module.hpp, class <Module>Module, library
# mpcde_<module>. Rows: harness[|parameter overrides (YAML)]; a harness named <module>_<variant>
# runs that module with the overrides.
set(modules depth_mapper detector tracker yaw_planner traj_optimizer
    "traj_optimizer_shared|{neighbour_source: shared}" flight_bridge scripted_pilot)
foreach(row ${modules})
  string(REPLACE "|" ";" fields "${row}")
  list(GET fields 0 harness)
  list(LENGTH fields n)
  set(overrides "{}")
  if(n GREATER 1)
    list(GET fields 1 overrides)
  endif()
  string(REGEX REPLACE "_shared$" "" module ${harness})
  string(REPLACE "_" ";" words ${module})
  set(class "")
  foreach(word ${words})
    string(SUBSTRING ${word} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${word} 1 -1 rest)
    string(APPEND class "${first}${rest}")
  endforeach()
  mpcde_add_fuzzer(fuzz_${harness} SOURCES module_fuzzer.cpp LIBS mpcde_${module}
    DEFINITIONS MPCDE_FUZZ_MODULE_HEADER="mpcde/${module}/${module}_module.hpp"
                MPCDE_FUZZ_MODULE_CLASS=mpcde::${module}::${class}Module
                MPCDE_FUZZ_MODULE_NAME="${module}" MPCDE_FUZZ_MODULE_PARAMS="${overrides}")
endforeach()

add_custom_target(mpcde_fuzzers DEPENDS ${fuzzers})
