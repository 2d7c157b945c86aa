# The planner on the simulator's random forests: tests and the replan benchmark.
mpcde_add_test(traj_optimizer_world_test SOURCES trajectory_planner_forest_test.cpp
               LIBS mpcde_traj_optimizer_algo mpcde_sim_world)

mpcde_add_benchmark(traj_optimizer_bench SOURCES traj_optimizer_bench.cpp
  LIBS mpcde_traj_optimizer mpcde_sim_world)
