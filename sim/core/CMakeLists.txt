# The simulator: scenarios, the step loop over every drone's bus, sensors, comm models, metrics,
# the hosted drone stack (the `mpcde` command that runs it is in sim/app/).
add_library(mpcde_sim
  src/comm_model.cpp
  src/drone_stack.cpp
  src/encounter_generator.cpp
  src/metrics.cpp
  src/odometry_model.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/files.cpp
  src/worker_pool.cpp)
target_include_directories(mpcde_sim PUBLIC include)
target_link_libraries(mpcde_sim PUBLIC
  mpcde_runtime mpcde_sim_world mpcde_sim_dynamics nlohmann_json::nlohmann_json
  mpcde_scripted_pilot mpcde_depth_mapper mpcde_detector mpcde_tracker mpcde_yaw_planner mpcde_traj_optimizer
  mpcde_flight_bridge mpcde_px4_bridge)

mpcde_add_test(sim_core_test
  SOURCES test/scenario_test.cpp test/comm_model_test.cpp test/simulator_test.cpp
          test/encounter_generator_test.cpp test/worker_pool_test.cpp
  LIBS mpcde_sim)
target_compile_definitions(sim_core_test PRIVATE MPCDE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")

mpcde_add_benchmark(sim_bench SOURCES bench/sim_bench.cpp LIBS mpcde_sim)
target_compile_definitions(sim_bench PRIVATE MPCDE_SCENARIO_DIR="${PROJECT_SOURCE_DIR}/sim/scenarios")
