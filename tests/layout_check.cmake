# The layering rule (issue 21): flight code in modules/ depends on nothing above it, so no file
# there includes a header of the simulator, the log tools or the replay (mpcde/sim/, mpcde/logs/,
# mpcde/replay/, mpcde/analysis/). The evaluation harnesses that still live in modules/ are listed
# below until they move out; the list can only shrink: a listed file that no longer breaks the
# rule fails the check too, so that it is taken off.
# Run with -DSOURCE=<repository root>.
cmake_minimum_required(VERSION 3.22)
set(not_yet_moved
  modules/depth_mapper/forest_flight.cpp
  modules/depth_mapper/forest_flight.hpp
  modules/detector/scene_sampler.cpp
  modules/detector/scene_sampler.hpp
  modules/tracker/log_replay.cpp
  modules/traj_optimizer/traj_optimizer_bench.cpp
  modules/traj_optimizer/trajectory_planner_test.cpp
  modules/yaw_planner/corridor_flight.cpp
  modules/yaw_planner/corridor_flight.hpp)
file(GLOB_RECURSE files RELATIVE ${SOURCE} ${SOURCE}/modules/*.cpp ${SOURCE}/modules/*.hpp)
set(breaking "")
foreach(f ${files})
  file(STRINGS ${SOURCE}/${f} upward REGEX "^[ \t]*#[ \t]*include[ \t]+[\"<]mpcde/(sim|logs|replay|analysis)/")
  if(upward)
    list(APPEND breaking ${f})
  endif()
endforeach()
set(problems "")
foreach(f ${breaking})
  if(NOT f IN_LIST not_yet_moved)
    string(APPEND problems "\n  ${f} includes from sim/, logs/ or the replay: flight code may not")
  endif()
endforeach()
foreach(f ${not_yet_moved})
  if(NOT f IN_LIST breaking)
    string(APPEND problems "\n  ${f} no longer breaks the rule (or is gone): take it off the list")
  endif()
endforeach()
if(problems)
  message(FATAL_ERROR "layout check (tests/layout_check.cmake):${problems}")
endif()
