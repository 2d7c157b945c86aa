# Every row of a module's parameter table, as its process prints it (--print-params), must stand
# in the module's README, so that the one place the parameters are documented says what the code
# declares: names, defaults, units, ranges and meanings.
#   EXE      the module's process
#   README   the module's README.md
#   SOURCE   the source tree, which the README writes `<source>` (defaults inside the tree)
execute_process(COMMAND ${EXE} --print-params RESULT_VARIABLE rc OUTPUT_VARIABLE table
                ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --print-params failed (exit ${rc}): ${err}")
endif()
file(READ ${README} readme)
string(REGEX REPLACE "([][+.*^$()|?\\])" "\\\\\\1" source_pattern "${SOURCE}")
string(REGEX REPLACE "${source_pattern}(/[^ |]*)" "`<source>\\1`" table "${table}")
# Row by row without CMake lists, which would split rows at their semicolons and brackets.
set(missing "")
set(rest "${table}")
while(NOT rest STREQUAL "")
  string(FIND "${rest}" "\n" end)
  if(end EQUAL -1)
    set(row "${rest}")
    set(rest "")
  else()
    string(SUBSTRING "${rest}" 0 ${end} row)
    math(EXPR next "${end} + 1")
    string(SUBSTRING "${rest}" ${next} -1 rest)
  endif()
  if(NOT row STREQUAL "")
    string(FIND "${readme}" "${row}" at)
    if(at EQUAL -1)
      string(APPEND missing "\n  ${row}")
    endif()
  endif()
endwhile()
if(NOT missing STREQUAL "")
  message(FATAL_ERROR "${README} lacks these rows of `${EXE} --print-params`:${missing}\n"
                      "paste the printed table over the README's")
endif()
