# The layering rules (issue 21), run as the ctest `layout_check`:
# 1. Flight code in modules/ depends on nothing above it: no file there includes a header of the
#    simulator, its evaluation harnesses, the log tools or the replay (mpcde/sim/, mpcde/eval/,
#    mpcde/logs/, mpcde/replay/, mpcde/analysis/).
# 2. Headers are included by their path (mpcde/<lib>/x.hpp): an include by bare name
#    ("x.hpp") must name a file beside the including one, never another folder's header.
# Run with -DSOURCE=<repository root>.
cmake_minimum_required(VERSION 3.22)
set(problems "")

file(GLOB_RECURSE flight_code RELATIVE ${SOURCE} ${SOURCE}/modules/*.cpp ${SOURCE}/modules/*.hpp)
foreach(f ${flight_code})
  file(STRINGS ${SOURCE}/${f} upward
       REGEX "^[ \t]*#[ \t]*include[ \t]+[\"<]mpcde/(sim|eval|logs|replay|analysis)/")
  if(upward)
    string(APPEND problems "\n  ${f} includes from sim/, logs/ or the replay: flight code may not")
  endif()
endforeach()

set(code "")
foreach(top modules sim logs procman tests)
  file(GLOB_RECURSE found RELATIVE ${SOURCE} ${SOURCE}/${top}/*.cpp ${SOURCE}/${top}/*.hpp)
  list(APPEND code ${found})
endforeach()
foreach(f ${code})
  file(STRINGS ${SOURCE}/${f} bare REGEX "^[ \t]*#[ \t]*include[ \t]+\"[^\"/]+\"")
  get_filename_component(dir ${f} DIRECTORY)
  foreach(line ${bare})
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]+\"([^\"/]+)\".*" "\\1" name "${line}")
    if(NOT EXISTS ${SOURCE}/${dir}/${name})
      string(APPEND problems "\n  ${f} includes \"${name}\" by bare name: include it by its path")
    endif()
  endforeach()
endforeach()

if(problems)
  message(FATAL_ERROR "layout check (tests/layout_check.cmake):${problems}")
endif()
