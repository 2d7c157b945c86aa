# Log tools: reading run logs (with precise damage reports), the simulator's truth as a
# timeline, and the `mpcde-log` command.
add_library(mpcde_logs tools/src/log_dump.cpp tools/src/log_reader.cpp tools/src/message_fields.cpp
            tools/src/truth_timeline.cpp)
target_include_directories(mpcde_logs PUBLIC tools/include)
target_link_libraries(mpcde_logs PUBLIC mpcde_lcmtypes Eigen3::Eigen nlohmann_json::nlohmann_json)

# MCAP (https://mcap.dev/spec): the writer, and run logs exported to it (`mpcde-log mcap`).
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)  # base64 of a point cloud's bytes
add_library(mpcde_mcap mcap/src/mcap_writer.cpp mcap/src/mcap_export.cpp mcap/src/foxglove_scene.cpp)
target_include_directories(mpcde_mcap PUBLIC mcap/include)
target_link_libraries(mpcde_mcap PUBLIC mpcde_logs PRIVATE mpcde_runtime mpcde_trajectory mpcde_geometry PkgConfig::ZSTD PkgConfig::LZ4 ZLIB::ZLIB OpenSSL::Crypto)

# The live view: the Foxglove WebSocket protocol onto the drones' buses (mpcde-foxglove-bridge).
find_package(websocketpp REQUIRED)
add_library(mpcde_foxglove foxglove/src/foxglove_bridge.cpp)
target_include_directories(mpcde_foxglove PUBLIC foxglove/include)
target_link_libraries(mpcde_foxglove PUBLIC mpcde_mcap)
add_executable(mpcde-foxglove-bridge foxglove/src/foxglove_bridge_main.cpp)
target_link_libraries(mpcde-foxglove-bridge PRIVATE mpcde_foxglove mpcde_runtime websocketpp::websocketpp
                      Threads::Threads CLI11::CLI11)

add_executable(mpcde-log tools/src/mpcde_log_main.cpp)
target_link_libraries(mpcde-log PRIVATE mpcde_logs mpcde_mcap mpcde_analysis mpcde_cpu_build PkgConfig::LCM CLI11::CLI11)

# Run analysis and plots: `mpcde-log analyze | video | bars`.
add_subdirectory(analysis)

mpcde_add_test(logs_test SOURCES tools/test/log_dump_test.cpp tools/test/log_reader_test.cpp
               tools/test/message_fields_test.cpp
               tools/test/truth_timeline_test.cpp
               LIBS mpcde_logs mpcde_runtime PkgConfig::LCM)
add_subdirectory(replay)
