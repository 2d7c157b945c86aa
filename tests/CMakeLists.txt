# Integration tests across the framework (unit tests live beside each module's algorithm).
mpcde_add_test(message_roundtrip_test SOURCES message_roundtrip_test.cpp LIBS mpcde_runtime)
target_compile_definitions(message_roundtrip_test PRIVATE
  MPCDE_LCMTYPES_DIR="${PROJECT_SOURCE_DIR}/lcmtypes")

mpcde_add_test(bus_isolation_test SOURCES bus_isolation_test.cpp LIBS mpcde_runtime)

mpcde_add_test(channels_doc_test SOURCES channels_doc_test.cpp LIBS mpcde_runtime)
target_compile_definitions(channels_doc_test PRIVATE MPCDE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_subdirectory(replay)
