# Fig. 6: six drones cross a dense forest at 0.5, 1.0 and 2.0 m/s; success rate per method.
#   mpcde        the full pipeline, communication denied
#   noyaw        ablation: the same pipeline with the camera locked to the flight direction
#   share_fov    baseline (the paper's EGO-Swarm adjustment): the same trajectory optimiser fed
#                with the other drones' trajectories, delivered only while the sender is in the
#                receiver's field of view and line of sight; heading-locked camera
#   share_fov_delay   the same with 0.5 s delay (the paper's R-MADER adjustment)
#   nowatch      MP-CDE without the yaw planner's watch: the paper's modes alone (modules/yaw_planner/README.md)
#   watchknown   the watch's looks at tracked neighbours alone
#   comfort      MP-CDE with the optimiser's comfort term (off by default; modules/traj_optimizer/README.md)
#   watchbound   the watch with its looks bounded by the decision margin (watch_bound_by_margin)
# The yaw planner judges Eq. 1 at the MISSION's speed limit (vehicle.max_vel) in every variant.
# Time limits leave about twice the nominal flight time (18 m at the speed limit); at 0.5 m/s
# more (120 s against 36 s nominal): six drones untangling in the centre took up to 71 s.
# Run one speed: build/bin/mpcde batch sim/suites/swarm_speed.yaml --variant '*_v1.0'
name: swarm_speed
scenario: ../scenarios/swarm6_dense.yaml
seeds: {first: 1, count: 30}
variants:
  - {name: mpcde_v1.0, set: [vehicle.max_vel=1.0, duration_s=45]}
  - {name: nowatch_v1.0, set: [vehicle.max_vel=1.0, duration_s=45, modules.yaw_planner.enable_watching=false]}
  - {name: watchknown_v1.0, set: [vehicle.max_vel=1.0, duration_s=45, modules.yaw_planner.watch_empty_bearings=false]}
  - {name: comfort_v1.0, set: [vehicle.max_vel=1.0, duration_s=45, modules.traj_optimizer.comfort_distance_m=1.5]}
  - {name: watchbound_v1.0, set: [vehicle.max_vel=1.0, duration_s=45, modules.yaw_planner.watch_bound_by_margin=true]}
  - {name: noyaw_v1.0, set: [vehicle.max_vel=1.0, duration_s=45, modules.yaw_planner.planner=heading]}
  - name: share_fov_v1.0
    set: [vehicle.max_vel=1.0, duration_s=45, pilot=sharing, "latency_s={}", "modules={}",
          modules.traj_optimizer.neighbour_source=shared, modules.yaw_planner.planner=heading,
          comm.model=fov]
  - name: share_fov_delay_v1.0
    set: [vehicle.max_vel=1.0, duration_s=45, pilot=sharing, "latency_s={}", "modules={}",
          modules.traj_optimizer.neighbour_source=shared, modules.yaw_planner.planner=heading,
          comm.model=fov, comm.delay_s=0.5]
  - {name: mpcde_v2.0, set: [vehicle.max_vel=2.0, duration_s=30]}
  - {name: noyaw_v2.0, set: [vehicle.max_vel=2.0, duration_s=30, modules.yaw_planner.planner=heading]}
  - name: share_fov_v2.0
    set: [vehicle.max_vel=2.0, duration_s=30, pilot=sharing, "latency_s={}", "modules={}",
          modules.traj_optimizer.neighbour_source=shared, modules.yaw_planner.planner=heading,
          comm.model=fov]
  - name: share_fov_delay_v2.0
    set: [vehicle.max_vel=2.0, duration_s=30, pilot=sharing, "latency_s={}", "modules={}",
          modules.traj_optimizer.neighbour_source=shared, modules.yaw_planner.planner=heading,
          comm.model=fov, comm.delay_s=0.5]
  - {name: mpcde_v0.5, set: [vehicle.max_vel=0.5, duration_s=120]}
  - {name: noyaw_v0.5, set: [vehicle.max_vel=0.5, duration_s=120, modules.yaw_planner.planner=heading]}
  - name: share_fov_v0.5
    set: [vehicle.max_vel=0.5, duration_s=120, pilot=sharing, "latency_s={}", "modules={}",
          modules.traj_optimizer.neighbour_source=shared, modules.yaw_planner.planner=heading,
          comm.model=fov]
  - name: share_fov_delay_v0.5
    set: [vehicle.max_vel=0.5, duration_s=120, pilot=sharing, "latency_s={}", "modules={}",
          modules.traj_optimizer.neighbour_source=shared, modules.yaw_planner.planner=heading,
          comm.model=fov, comm.delay_s=0.5]
