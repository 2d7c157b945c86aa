# A module's README must hold the parameter table its process prints (--print-params), whole and
# alone: every row the code declares, in its order, and no row it does not, so that the one place
# the parameters are documented says what the code declares: names, defaults, units, ranges and
# meanings.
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

string(FIND "${readme}" "${table}" at)
if(NOT at EQUAL -1)
  string(LENGTH "${table}" length)
  math(EXPR after "${at} + ${length}")
  string(SUBSTRING "${readme}" ${after} 1 next)
  if(NOT next STREQUAL "|")
    return()
  endif()
  message(FATAL_ERROR "${README}: rows after the table `${EXE} --print-params` prints, for "
                      "parameters the module does not declare")
endif()

# Not there whole: name the printed rows the README lacks, row by row without CMake lists,
# which would split rows at their semicolons and brackets.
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
    string(FIND "${readme}" "${row}" found)
    if(found EQUAL -1)
      string(APPEND missing "\n  ${row}")
    endif()
  endif()
endwhile()
if(missing STREQUAL "")
  set(missing "\n  (every row is there, but out of order or with other rows between)")
endif()
message(FATAL_ERROR "${README} does not hold the table `${EXE} --print-params` prints; "
                    "paste it over the README's. Rows it lacks:${missing}")
