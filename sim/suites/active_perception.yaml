# Table III: S_obs and success of one drone at three obstacle densities (sparse, medium, dense
# forest presets: 0.05 / 0.10 / 0.16 pillars per m2). The paper's rows compare Alg. 1's modes, so
# they run without the yaw planner's watch (not in the paper; on by default since the ninth
# generalisation report; modules/yaw_planner/README.md):
#   zhou         the lattice for information gain alone, no safety margin (Zhou et al. [26])
#   noexplore    Alg. 1 without the exploring mode
#   notrack      Alg. 1 without the tracking mode
#   mpcde        Alg. 1, the paper's full method
# and the rows of the default, with the watch:
#   watch        MP-CDE as it flies by default (Alg. 1 and the watch)
#   watchnoexplore  the default without the exploring mode: what exploring adds with the watch on
#   watchknown   the watch's looks at tracked neighbours alone (watch_empty_bearings: false)
name: active_perception
scenario: ../scenarios/perception_single.yaml
seeds: {first: 1, count: 5}
variants:
  - {name: zhou_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.planner=zhou]}
  - {name: noexplore_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_watching=false, modules.yaw_planner.enable_exploring=false]}
  - {name: notrack_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_watching=false, modules.yaw_planner.enable_tracking=false]}
  - {name: mpcde_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_watching=false]}
  - {name: watch_sparse, set: [world.random_forest.preset=sparse]}
  - {name: watchnoexplore_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_exploring=false]}
  - {name: watchknown_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.watch_empty_bearings=false]}
  - {name: zhou_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.planner=zhou]}
  - {name: noexplore_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_watching=false, modules.yaw_planner.enable_exploring=false]}
  - {name: notrack_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_watching=false, modules.yaw_planner.enable_tracking=false]}
  - {name: mpcde_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_watching=false]}
  - {name: watch_medium, set: [world.random_forest.preset=medium]}
  - {name: watchnoexplore_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_exploring=false]}
  - {name: watchknown_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.watch_empty_bearings=false]}
  - {name: zhou_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.planner=zhou]}
  - {name: noexplore_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_watching=false, modules.yaw_planner.enable_exploring=false]}
  - {name: notrack_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_watching=false, modules.yaw_planner.enable_tracking=false]}
  - {name: mpcde_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_watching=false]}
  - {name: watch_dense, set: [world.random_forest.preset=dense]}
  - {name: watchnoexplore_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_exploring=false]}
  - {name: watchknown_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.watch_empty_bearings=false]}
