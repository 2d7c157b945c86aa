# Faults (issue 20): the swarm scenario at 1 m/s on its seeds 1-10, one variant per fault, each on
# every drone (the simulator injects them: `faults:` in sim/README.md; what was done is in each
# run's result.json under "faults").
#   none          no fault: the swarm suite's mpcde_v1.0 on these seeds
#   drop30        30 % of DEPTH, RGB and ODOMETRY lost, each message drawn apart
#   kill_opt      the trajectory optimiser killed mid-flight, drone k at 2k + 1 s, made afresh
#                 2 s later (a slow respawn: the flight bridge's planner timeout of 1.5 s passes)
#   glitch1       one odometry message stamped 10 s ahead, at 5 s
#   glitch50      half a second of odometry (50 messages) stamped 10 s ahead, from 5 s
# Run: build/bin/mpcde batch sim/suites/faults.yaml --cores 2
name: faults
scenario: ../scenarios/swarm6_dense.yaml
seeds: {first: 1, count: 10}
variants:
  - {name: none, set: [vehicle.max_vel=1.0, duration_s=45]}
  - name: drop30
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{drop: DEPTH, share: 0.3}, {drop: RGB, share: 0.3}, {drop: ODOMETRY, share: 0.3}]"]
  - name: kill_opt
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{kill: traj_optimizer, at_s: 3, for_s: 2, drones: [1]},
                   {kill: traj_optimizer, at_s: 5, for_s: 2, drones: [2]},
                   {kill: traj_optimizer, at_s: 7, for_s: 2, drones: [3]},
                   {kill: traj_optimizer, at_s: 9, for_s: 2, drones: [4]},
                   {kill: traj_optimizer, at_s: 11, for_s: 2, drones: [5]},
                   {kill: traj_optimizer, at_s: 13, for_s: 2, drones: [6]}]"]
  - name: glitch1
    set: [vehicle.max_vel=1.0, duration_s=45, "faults=[{clock_jump: ODOMETRY, at_s: 5, offset_s: 10}]"]
  - name: glitch50
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{clock_jump: ODOMETRY, at_s: 5, offset_s: 10, messages: 50}]"]
