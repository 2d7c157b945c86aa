# Compiles every generated .java file under SRC into OUT (called by lcmtypes/CMakeLists.txt).
file(GLOB_RECURSE sources ${SRC}/*.java)
execute_process(COMMAND ${JAVAC} -nowarn -d ${OUT} -cp ${CLASSPATH} ${sources} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "javac failed on the generated message types")
endif()
