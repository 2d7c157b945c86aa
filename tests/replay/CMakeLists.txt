# Process replay tests: committed inputs (data/, cut from cross2 runs by regenerate.sh), committed
# replayed outputs (references/). `MPCDE_UPDATE_REFERENCES=1 ctest -R replay` rewrites the
# references; see logs/README.md.
set(REPLAY_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
set(REPLAY_REFERENCES ${CMAKE_CURRENT_SOURCE_DIR}/references)

# replay_case(TEST_NAME MODE reference|changed|recording MODULE m INPUT file DRONE n
#             [RUN ARGS...] [DIFF ARGS...] [CHANNELS ...])
function(replay_case name)
  cmake_parse_arguments(ARG "" "MODE;MODULE;INPUT;DRONE" "RUN;DIFF;CHANNELS" ${ARGN})
  string(JOIN "|" run_args ${ARG_RUN})
  string(JOIN "|" diff_args ${ARG_DIFF})
  string(JOIN "|" channels ${ARG_CHANNELS})
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND}
    -DREPLAY=$<TARGET_FILE:mpcde-replay> -DMPCDE_LOG=$<TARGET_FILE:mpcde-log>
    -DMODE=${ARG_MODE} -DMODULE=${ARG_MODULE} -DDRONE=${ARG_DRONE}
    -DINPUT=${REPLAY_DATA}/${ARG_INPUT} -DREFERENCE=${REPLAY_REFERENCES}/${ARG_MODULE}.lcmlog
    -DOUT=${CMAKE_CURRENT_BINARY_DIR}/${name}.lcmlog
    -DRUN_ARGS=${run_args} -DDIFF_ARGS=${diff_args} -DCHANNELS=${channels}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case.cmake)
  set_tests_properties(${name} PROPERTIES TIMEOUT 120)
endfunction()

# What each module's replay must reproduce of its reference. Replays are deterministic; the
# tolerances (1e-9 in metres, seconds, radians) only absorb floating-point differences between
# builds, far below any change of behaviour (replay.tracker.parameter_change shows one caught).
set(tracker_diff --tolerance tracks=1e-9)
set(flight_bridge_diff --tolerance *=1e-9)
set(yaw_planner_diff --tolerance *=1e-9)
# The optimiser's warnings quote its numbers in text, which a tolerance cannot reach; their
# count (STATUS_TRAJ_OPTIMIZER.warnings) is still compared.
set(traj_optimizer_diff --tolerance pieces=1e-9 --ignore STATUS_TRAJ_OPTIMIZER.last_error)

# Input log and drone (regenerate.sh records them); each module runs with its default parameters,
# as in the recording.
set(tracker_input tracker.lcmlog 2)
set(flight_bridge_input flight_bridge.lcmlog 2)
set(yaw_planner_input planners.lcmlog 1)
set(traj_optimizer_input planners.lcmlog 1)

set(tracker_outputs TRACKS STATUS_TRACKER)
set(flight_bridge_outputs SETPOINT STATUS_FLIGHT_BRIDGE)
set(yaw_planner_outputs YAW_PLAN REPLAN_REQUEST STATUS_YAW_PLANNER)
set(traj_optimizer_outputs TRAJECTORY STATUS_TRAJ_OPTIMIZER)

foreach(module tracker flight_bridge yaw_planner traj_optimizer)
  list(GET ${module}_input 0 input)
  list(GET ${module}_input 1 drone)
  replay_case(replay.${module} MODE reference MODULE ${module} INPUT ${input} DRONE ${drone}
              DIFF ${${module}_diff})
  # The same module on the same drone's bus as one log (unprefixed), against what the
  # simulator recorded it publishing: replay is faithful, not merely repeatable.
  replay_case(replay.${module}.matches_recording MODE recording MODULE ${module}
              INPUT ${input} DRONE ${drone} DIFF ${${module}_diff}
              CHANNELS ${${module}_outputs})
endforeach()

# A small change of a parameter must fail the diff, tolerances and all: the AKF's starting
# process noise (2 -> 2.2 m^2/s^3), the yaw lattice's candidates (64 -> 48, while exploring).
replay_case(replay.tracker.parameter_change MODE changed MODULE tracker INPUT tracker.lcmlog
            DRONE 2 RUN --set process_noise_psd=2.2 DIFF ${tracker_diff} CHANNELS TRACKS)
replay_case(replay.yaw_planner.parameter_change MODE changed MODULE yaw_planner
            INPUT planners.lcmlog DRONE 1 RUN --set candidate_yaws=48
            DIFF ${yaw_planner_diff} CHANNELS YAW_PLAN)
foreach(module tracker yaw_planner)
  # In update mode the reference is rewritten first.
  set_tests_properties(replay.${module}.parameter_change PROPERTIES DEPENDS replay.${module})
endforeach()

mpcde_add_test(replay_cli_test SOURCES replay_cli_test.cpp LIBS)
target_compile_definitions(replay_cli_test PRIVATE
  MPCDE_REPLAY_BIN="$<TARGET_FILE:mpcde-replay>" MPCDE_REPLAY_DATA="${REPLAY_DATA}"
  MPCDE_REPLAY_REFERENCES="${REPLAY_REFERENCES}")
add_dependencies(replay_cli_test mpcde-replay)
