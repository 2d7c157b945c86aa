# MAVLink 2 for the PX4 bridge and the simulator's test vehicle: the codec (framing, CRC, the
# messages they exchange), mpcde's frames against PX4's, and the links (UDP, serial, in memory).
add_library(mpcde_mavlink protocol.cpp messages.cpp frames.cpp link.cpp)
target_include_directories(mpcde_mavlink PUBLIC include)
target_link_libraries(mpcde_mavlink PUBLIC Eigen3::Eigen)

mpcde_add_test(mavlink_test SOURCES mavlink_test.cpp LIBS mpcde_mavlink util)

# mavlink_codec: a tool that encodes and decodes with this codec, for the cross-check against
# node-mavlink (tests/mavlink).
add_executable(mavlink-codec-check codec_check_main.cpp)
target_link_libraries(mavlink-codec-check PRIVATE mpcde_mavlink nlohmann_json::nlohmann_json)
set_target_properties(mavlink-codec-check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
