# Simulated targets, the EuRoC flight and a detector model; the tracker module replayed offline
# on simulator logs' DETECTIONS, scored against their truth; the AKF-versus-KF evaluation.
add_library(mpcde_tracker_simulation target_simulation.cpp)
target_include_directories(mpcde_tracker_simulation PUBLIC include)
target_link_libraries(mpcde_tracker_simulation PUBLIC mpcde_tracker_algo)

add_library(mpcde_tracker_log_replay log_replay.cpp)
target_include_directories(mpcde_tracker_log_replay PUBLIC include)
target_link_libraries(mpcde_tracker_log_replay PUBLIC mpcde_tracker PRIVATE mpcde_logs)

add_executable(mpcde-tracker-eval tracker_eval.cpp)
target_link_libraries(mpcde-tracker-eval PRIVATE
  mpcde_tracker_simulation mpcde_tracker_log_replay CLI11::CLI11)

mpcde_add_test(tracker_world_test SOURCES neighbour_tracker_test.cpp LIBS mpcde_tracker_simulation)

mpcde_add_test(tracker_log_replay_test SOURCES log_replay_test.cpp LIBS mpcde_tracker_log_replay)
