# C++ headers and a Java jar (for lcm-spy) generated from every .lcm file here.
file(GLOB LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
set(CPP_OUT ${CMAKE_CURRENT_BINARY_DIR}/cpp)
set(JAVA_OUT ${CMAKE_CURRENT_BINARY_DIR}/java)
set(STAMP ${CMAKE_CURRENT_BINARY_DIR}/cpp.stamp)

add_custom_command(
  OUTPUT ${STAMP}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CPP_OUT}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CPP_OUT}
  COMMAND lcm-gen --cpp --cpp-std c++11 --cpp-hpath ${CPP_OUT} ${LCM_FILES}
  # lcm-gen 1.3.1 sizes variable arrays from the wire before checking the buffer: bound them.
  COMMAND ${CMAKE_COMMAND} -DDIR=${CPP_OUT}/mpcde -P ${CMAKE_CURRENT_SOURCE_DIR}/bound_array_lengths.cmake
  # Every type's fields by name, for the tools that compare or check messages field by field.
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR} -DOUT=${CPP_OUT}/mpcde/fields.hpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/field_visitors.cmake
  COMMAND ${CMAKE_COMMAND} -E touch ${STAMP}
  DEPENDS ${LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/bound_array_lengths.cmake
          ${CMAKE_CURRENT_SOURCE_DIR}/field_visitors.cmake
  COMMENT "lcm-gen: C++ message types")
add_custom_target(mpcde_lcmtypes_cpp DEPENDS ${STAMP})

add_library(mpcde_lcmtypes INTERFACE)
add_dependencies(mpcde_lcmtypes mpcde_lcmtypes_cpp)
target_include_directories(mpcde_lcmtypes INTERFACE ${CPP_OUT})
target_link_libraries(mpcde_lcmtypes INTERFACE PkgConfig::LCM)
# LCM 1.3.1's coretypes decode doubles and floats by writing through int64_t* / int32_t*: under
# strict aliasing an optimising compiler may keep the values a message held before decode().
target_compile_options(mpcde_lcmtypes INTERFACE -fno-strict-aliasing)

set(JAR ${CMAKE_BINARY_DIR}/share/mpcde_lcmtypes.jar)
add_custom_command(
  OUTPUT ${JAR}
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${JAVA_OUT}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${JAVA_OUT}/classes
  COMMAND lcm-gen --java --jpath ${JAVA_OUT}/src ${LCM_FILES}
  COMMAND ${CMAKE_COMMAND} -DSRC=${JAVA_OUT}/src -DOUT=${JAVA_OUT}/classes
          -DJAVAC=${Java_JAVAC_EXECUTABLE} -DCLASSPATH=/usr/share/java/lcm.jar
          -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_java.cmake
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/share
  COMMAND ${Java_JAR_EXECUTABLE} cf ${JAR} -C ${JAVA_OUT}/classes .
  DEPENDS ${LCM_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/compile_java.cmake
  COMMENT "lcm-gen: Java message types for lcm-spy")
add_custom_target(mpcde_lcmtypes_jar ALL DEPENDS ${JAR})
