# The neighbour tracker (paper Sec. IV-B): filter, association and track management (pure), the
# LCM shell. The planners' prediction query is mpcde_neighbour_prediction (modules/common/); the
# AKF-versus-KF evaluation and the tests on simulated targets are in sim/eval/tracker/.
add_library(mpcde_tracker_algo hungarian.cpp cv_filter.cpp neighbour_tracker.cpp)
target_include_directories(mpcde_tracker_algo PUBLIC include)
target_link_libraries(mpcde_tracker_algo PUBLIC Eigen3::Eigen mpcde_geometry)

add_library(mpcde_tracker tracker_module.cpp)
target_link_libraries(mpcde_tracker PUBLIC mpcde_tracker_algo mpcde_runtime)

add_executable(mpcde-tracker main.cpp)
target_link_libraries(mpcde-tracker PRIVATE mpcde_tracker)

mpcde_add_test(tracker_test
  SOURCES hungarian_test.cpp cv_filter_test.cpp tracker_module_test.cpp
  LIBS mpcde_tracker)

mpcde_add_benchmark(tracker_bench SOURCES tracker_bench.cpp LIBS mpcde_tracker_algo)
