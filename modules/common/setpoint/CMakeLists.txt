# SETPOINT as a value, both ways: what the flight bridge and the scripted pilot send and what the
# simulator's vehicle flies.
add_library(mpcde_setpoint setpoint.cpp)
target_include_directories(mpcde_setpoint PUBLIC include)
target_link_libraries(mpcde_setpoint PUBLIC mpcde_lcmtypes Eigen3::Eigen)

mpcde_add_test(setpoint_test SOURCES setpoint_test.cpp LIBS mpcde_setpoint)
