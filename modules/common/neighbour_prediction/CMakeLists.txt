# TRACKS as predicted neighbour positions: what the yaw planner and the optimiser avoid.
add_library(mpcde_neighbour_prediction neighbour_predictor.cpp)
target_include_directories(mpcde_neighbour_prediction PUBLIC include)
target_link_libraries(mpcde_neighbour_prediction PUBLIC mpcde_lcmtypes Eigen3::Eigen)

mpcde_add_test(neighbour_prediction_test SOURCES neighbour_predictor_test.cpp
               LIBS mpcde_neighbour_prediction)
