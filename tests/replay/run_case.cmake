# One replay test, run by ctest as `cmake -D... -P run_case.cmake`. Lists are passed joined by '|'.
#   REPLAY, MPCDE_LOG   the mpcde-replay and mpcde-log executables
#   MODULE, DRONE       what is replayed
#   INPUT               the committed input log (a simulator log cut by `mpcde-replay cut`)
#   OUT                 where the replay is written (build tree)
#   MODE reference      replay, then diff against REFERENCE with DIFF_ARGS: must be equal. With
#                       MPCDE_UPDATE_REFERENCES=1 in the environment, REFERENCE is rewritten instead.
#   MODE changed        replay with RUN_ARGS (e.g. --set), then diff against REFERENCE with
#                       DIFF_ARGS: must be different, the report naming every channel in CHANNELS.
#   MODE recording      extract the drone's bus from INPUT (`mpcde-log extract`, unprefixed
#                       channels), replay that, then diff only CHANNELS against the recording:
#                       must be equal.
foreach(list RUN_ARGS DIFF_ARGS CHANNELS)
  string(REPLACE "|" ";" ${list} "${${list}}")
endforeach()

function(run_checked what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (exit ${rc})")
  endif()
endfunction()

set(replay_input "${INPUT}")
if(MODE STREQUAL "recording")
  set(replay_input "${OUT}.bus.lcmlog")
  run_checked("mpcde-log extract" ${MPCDE_LOG} extract ${INPUT} --drone ${DRONE} -o ${replay_input})
endif()
run_checked("replay of ${MODULE}" ${REPLAY} run --module ${MODULE} --log ${replay_input}
            --drone ${DRONE} --out ${OUT} ${RUN_ARGS})

if(MODE STREQUAL "reference" AND "$ENV{MPCDE_UPDATE_REFERENCES}" STREQUAL "1")
  get_filename_component(references ${REFERENCE} DIRECTORY)
  file(MAKE_DIRECTORY ${references})
  file(COPY_FILE ${OUT} ${REFERENCE})
  message("rewrote ${REFERENCE}")
  return()
endif()

set(against ${REFERENCE})
set(channel_args "")
if(MODE STREQUAL "recording")
  set(against ${replay_input})
  foreach(channel ${CHANNELS})
    list(APPEND channel_args --channel ${channel})
  endforeach()
endif()
execute_process(COMMAND ${REPLAY} diff ${against} ${OUT} ${channel_args} ${DIFF_ARGS}
                RESULT_VARIABLE rc OUTPUT_VARIABLE report ERROR_VARIABLE err)
message("${report}${err}")

if(MODE STREQUAL "changed")
  if(NOT rc EQUAL 1)
    message(FATAL_ERROR "the diff should have found the change of behaviour (exit ${rc}, not 1)")
  endif()
  foreach(channel ${CHANNELS})
    if(NOT report MATCHES "(^|\n)${channel} \\([a-z_]+\\): [^\n]*DIFFERENT")
      message(FATAL_ERROR "the report should name ${channel} as different")
    endif()
  endforeach()
elseif(NOT rc EQUAL 0)
  message(FATAL_ERROR "the replay differs (exit ${rc}); if the change of behaviour is intended, "
                      "rewrite the references: MPCDE_UPDATE_REFERENCES=1 ctest -R replay")
endif()
