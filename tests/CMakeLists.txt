# Integration tests across the framework (unit tests live beside each module's algorithm).
mpcde_add_test(message_roundtrip_test SOURCES message_roundtrip_test.cpp LIBS mpcde_runtime)
target_compile_definitions(message_roundtrip_test PRIVATE
  MPCDE_LCMTYPES_DIR="${PROJECT_SOURCE_DIR}/lcmtypes")

mpcde_add_test(bus_isolation_test SOURCES bus_isolation_test.cpp LIBS mpcde_runtime)

mpcde_add_test(channels_doc_test SOURCES channels_doc_test.cpp LIBS mpcde_runtime)
target_compile_definitions(channels_doc_test PRIVATE MPCDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_subdirectory(replay)

# Each module's README holds the parameter table its process prints.
foreach(module depth_mapper detector tracker yaw_planner traj_optimizer flight_bridge scripted_pilot px4_bridge)
  string(REPLACE "_" "-" exe "mpcde-${module}")
  add_test(NAME params_doc.${module}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:${exe}>
                   -DREADME=${PROJECT_SOURCE_DIR}/modules/${module}/README.md
                   -DSOURCE=${PROJECT_SOURCE_DIR}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/params_doc.cmake)
endforeach()

# Flight code (modules/) includes nothing from the layers above it.
add_test(NAME layout_check COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
                                   -P ${CMAKE_CURRENT_SOURCE_DIR}/layout_check.cmake)

# A suite on a real single-node Slurm cluster matches the same suite run locally (issue 22).
add_test(NAME slurm.batch_matches_local
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm/slurm_batch_test.sh $<TARGET_FILE:mpcde>
                 ${PROJECT_SOURCE_DIR}/sim/scenarios)
set_tests_properties(slurm.batch_matches_local PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)

# tools/lcm-spy and tools/lcm-logplayer-gui: their buses, the log played, the JDK starting them.
add_test(NAME tools.lcm_wrappers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tools/lcm_wrappers_test.sh $<TARGET_FILE:mpcde-log>
                 ${CMAKE_CURRENT_SOURCE_DIR}/replay/data/tracker.lcmlog)
set_tests_properties(tools.lcm_wrappers PROPERTIES TIMEOUT 120)

# `mpcde-log mcap` read back by the MCAP format's reference reader from npm (issue 23).
add_test(NAME mcap.reference_reader
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mcap/mcap_reference_test.sh $<TARGET_FILE:mpcde>
                 $<TARGET_FILE:mpcde-log> ${PROJECT_SOURCE_DIR}/sim/scenarios/cross2.yaml
                 ${CMAKE_BINARY_DIR}/npm/mcap)
set_tests_properties(mcap.reference_reader PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# mpcde-foxglove-bridge driven by Foxglove's own protocol client from npm (issue 23).
add_test(NAME foxglove.bridge_with_the_reference_client
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/bridge_test.sh $<TARGET_FILE:mpcde>
                 $<TARGET_FILE:mpcde-log> $<TARGET_FILE:mpcde-foxglove-bridge>
                 ${PROJECT_SOURCE_DIR}/sim/scenarios/cross2.yaml ${CMAKE_BINARY_DIR}/npm/foxglove)
set_tests_properties(foxglove.bridge_with_the_reference_client PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77
                     RUN_SERIAL TRUE)

# The MAVLink codec cross-checked against node-mavlink from npm (issue 24).
add_test(NAME mavlink.codec_against_node_mavlink
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mavlink/cross_check.sh $<TARGET_FILE:mavlink-codec-check>
                 ${CMAKE_BINARY_DIR}/npm/mavlink)
set_tests_properties(mavlink.codec_against_node_mavlink PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
