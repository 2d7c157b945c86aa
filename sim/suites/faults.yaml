# Faults (issue 20): the swarm scenario at 1 m/s on its seeds 1-10, one variant per fault, each on
# every drone (the simulator injects them: `faults:` in sim/README.md; what was done is in each
# run's result.json under "faults").
#   none          no fault: the swarm suite's mpcde_v1.0 on these seeds
#   drop30        30 % of DEPTH, RGB and ODOMETRY lost, each message drawn apart
#   kill_opt      the trajectory optimiser killed mid-flight, drone k at 2k + 1 s, made afresh
#                 2 s later (a slow respawn: the flight bridge's planner timeout of 1.5 s passes)
#   glitch1       one odometry message stamped 10 s ahead, at 5 s
#   glitch50      half a second of odometry (50 messages) stamped 10 s ahead, from 5 s
#   delay         camera images 0.1 s late, odometry 0.05 s late (a slow transport)
#   duplicate30   30 % of DEPTH, RGB and ODOMETRY messages arrive twice
#   reorder30     30 % of DEPTH, RGB and ODOMETRY messages arrive after the next one
#   corrupt5      5 % of DEPTH, RGB and ODOMETRY messages with 8 bytes overwritten at random
#   nan10         ten odometry messages with a NaN position, from 5 s
#   blackout2     the cameras (DEPTH and RGB) dark for 2 s, from 6 s
#   control       1 % of ODOMETRY lost: a fault too small to matter, which still makes every
#                 flight another sample of itself (what reseeding alone does to the success rate)
# Run: build/bin/mpcde batch sim/suites/faults.yaml --cores 2
name: faults
scenario: ../scenarios/swarm6_dense.yaml
seeds: {first: 1, count: 10}
variants:
  - {name: none, set: [vehicle.max_vel=1.0, duration_s=45]}
  - name: control
    set: [vehicle.max_vel=1.0, duration_s=45, "faults=[{drop: ODOMETRY, share: 0.01}]"]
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
  - name: delay
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{delay: DEPTH, by_s: 0.1}, {delay: RGB, by_s: 0.1}, {delay: ODOMETRY, by_s: 0.05}]"]
  - name: duplicate30
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{duplicate: DEPTH, share: 0.3}, {duplicate: RGB, share: 0.3},
                   {duplicate: ODOMETRY, share: 0.3}]"]
  - name: reorder30
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{reorder: DEPTH, share: 0.3}, {reorder: RGB, share: 0.3},
                   {reorder: ODOMETRY, share: 0.3}]"]
  - name: corrupt5
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{corrupt: DEPTH, share: 0.05, bytes: 8}, {corrupt: RGB, share: 0.05, bytes: 8},
                   {corrupt: ODOMETRY, share: 0.05, bytes: 8}]"]
  - name: nan10
    set: [vehicle.max_vel=1.0, duration_s=45, "faults=[{nan: ODOMETRY, at_s: 5, messages: 10}]"]
  - name: blackout2
    set: [vehicle.max_vel=1.0, duration_s=45,
          "faults=[{blackout: DEPTH, at_s: 6, for_s: 2}, {blackout: RGB, at_s: 6, for_s: 2}]"]
