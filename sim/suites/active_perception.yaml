# Table III: S_obs and success of one drone at three obstacle densities (sparse, medium, dense
# forest presets: 0.05 / 0.10 / 0.16 pillars per m2), for
#   zhou         the lattice for information gain alone, no safety margin (Zhou et al. [26])
#   noexplore    MP-CDE without the exploring mode
#   notrack      MP-CDE without the tracking mode
#   mpcde        the full method
#   watch        MP-CDE with the yaw planner's watch (not in the paper, off by default;
#                modules/yaw_planner/README.md)
#   watchnoexplore  the watch without the exploring mode: what exploring adds with the watch on
#   watchknown   the watch's looks at tracked neighbours alone (watch_empty_bearings: false)
name: active_perception
scenario: ../scenarios/perception_single.yaml
seeds: {first: 1, count: 5}
variants:
  - {name: zhou_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.planner=zhou]}
  - {name: noexplore_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_exploring=false]}
  - {name: notrack_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_tracking=false]}
  - {name: mpcde_sparse, set: [world.random_forest.preset=sparse]}
  - {name: watch_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_watching=true]}
  - {name: watchnoexplore_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_watching=true, modules.yaw_planner.enable_exploring=false]}
  - {name: watchknown_sparse, set: [world.random_forest.preset=sparse, modules.yaw_planner.enable_watching=true, modules.yaw_planner.watch_empty_bearings=false]}
  - {name: zhou_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.planner=zhou]}
  - {name: noexplore_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_exploring=false]}
  - {name: notrack_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_tracking=false]}
  - {name: mpcde_medium, set: [world.random_forest.preset=medium]}
  - {name: watch_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_watching=true]}
  - {name: watchnoexplore_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_watching=true, modules.yaw_planner.enable_exploring=false]}
  - {name: watchknown_medium, set: [world.random_forest.preset=medium, modules.yaw_planner.enable_watching=true, modules.yaw_planner.watch_empty_bearings=false]}
  - {name: zhou_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.planner=zhou]}
  - {name: noexplore_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_exploring=false]}
  - {name: notrack_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_tracking=false]}
  - {name: mpcde_dense, set: [world.random_forest.preset=dense]}
  - {name: watch_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_watching=true]}
  - {name: watchnoexplore_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_watching=true, modules.yaw_planner.enable_exploring=false]}
  - {name: watchknown_dense, set: [world.random_forest.preset=dense, modules.yaw_planner.enable_watching=true, modules.yaw_planner.watch_empty_bearings=false]}
