# The neighbour tracker (paper Sec. IV-B): filter, association and track management (pure), the
# planners' prediction query (its own small library), the LCM shell, the AKF-versus-KF evaluation.
add_library(mpcde_tracker_algo hungarian.cpp cv_filter.cpp neighbour_tracker.cpp)
target_include_directories(mpcde_tracker_algo PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mpcde_tracker_algo PUBLIC Eigen3::Eigen)

# What the yaw planner and trajectory optimiser link: TRACKS -> predicted neighbour positions.
add_library(mpcde_tracker_prediction neighbour_predictor.cpp)
target_include_directories(mpcde_tracker_prediction PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mpcde_tracker_prediction PUBLIC mpcde_lcmtypes Eigen3::Eigen)

add_library(mpcde_tracker tracker_module.cpp)
target_link_libraries(mpcde_tracker PUBLIC mpcde_tracker_algo mpcde_runtime)

add_executable(mpcde-tracker main.cpp)
target_link_libraries(mpcde-tracker PRIVATE mpcde_tracker)

# Simulated targets, the EuRoC flight and a detector model: for the evaluation and the tests.
add_library(mpcde_tracker_simulation target_simulation.cpp)
target_link_libraries(mpcde_tracker_simulation PUBLIC mpcde_tracker_algo)

# The tracker module replayed offline on simulator logs' DETECTIONS, scored against their truth.
add_library(mpcde_tracker_log_replay log_replay.cpp)
target_link_libraries(mpcde_tracker_log_replay PUBLIC mpcde_tracker PRIVATE mpcde_logs)

add_executable(mpcde-tracker-eval tracker_eval.cpp)
target_link_libraries(mpcde-tracker-eval PRIVATE
  mpcde_tracker_simulation mpcde_tracker_log_replay CLI11::CLI11)

mpcde_add_test(tracker_test
  SOURCES hungarian_test.cpp cv_filter_test.cpp neighbour_tracker_test.cpp
          neighbour_predictor_test.cpp tracker_module_test.cpp
  LIBS mpcde_tracker mpcde_tracker_prediction mpcde_tracker_simulation)

mpcde_add_test(tracker_log_replay_test SOURCES log_replay_test.cpp LIBS mpcde_tracker_log_replay)

mpcde_add_benchmark(tracker_bench SOURCES tracker_bench.cpp LIBS mpcde_tracker_algo)
