# Quadrotor dynamics model and geometric tracking controller for the simulator: a pure algorithm
# library (Eigen only, no I/O).
add_library(mpcde_sim_dynamics
  src/attitude.cpp
  src/controller.cpp
  src/mavlink_test_vehicle.cpp
  src/offboard_link.cpp
  src/quadrotor.cpp)
target_include_directories(mpcde_sim_dynamics PUBLIC include)
target_link_libraries(mpcde_sim_dynamics PUBLIC Eigen3::Eigen mpcde_geometry mpcde_setpoint mpcde_mavlink)

mpcde_add_test(sim_dynamics_test
  SOURCES test/attitude_test.cpp test/quadrotor_test.cpp test/controller_test.cpp
          test/offboard_link_test.cpp
  LIBS mpcde_sim_dynamics)

mpcde_add_benchmark(sim_dynamics_bench
  SOURCES bench/dynamics_bench.cpp
  LIBS mpcde_sim_dynamics)
