# Process replay: one module of the drone stack on a recorded log (`mpcde-replay run`), the
# field-by-field comparison of replayed logs (`mpcde-replay diff`), and the cutting of simulator
# logs into small replay inputs (`mpcde-replay cut`).
add_library(mpcde_replay src/log_diff.cpp src/replay.cpp)
target_include_directories(mpcde_replay PUBLIC include)
target_link_libraries(mpcde_replay PUBLIC mpcde_logs mpcde_sim)

add_executable(mpcde-replay src/mpcde_replay_main.cpp)
target_link_libraries(mpcde-replay PRIVATE mpcde_replay CLI11::CLI11)

mpcde_add_test(replay_test
  SOURCES test/log_diff_test.cpp test/replay_test.cpp
  LIBS mpcde_replay)
