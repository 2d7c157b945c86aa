# Generalisation: encounters nobody tuned the method on, generated per seed from six families
# (`mpcde generate --list`; sim/core/include/mpcde/sim/encounter_generator.hpp), `seeds:` below,
# communication denied, the forest cycling through none, sparse, medium and dense with the seed.
# The seeds were split before any result was seen:
#   seeds 1-10   development: looked at, failures diagnosed, the method changed on them
#   seeds 11-30  the first report, run once (cff8888); their failures were then diagnosed, so
#                they are development seeds now (docs/experiments.md 6.2)
#   seeds 31-50  the second report, run once (ea767c3); their failures were then diagnosed, so
#                they are development seeds now (docs/experiments.md 6.4)
#   seeds 51-70  the third report, run once (1b0532f); their failures were then diagnosed, so
#                they are development seeds now (docs/experiments.md 6.6)
#   seeds 71-90  the fourth report, run once (1e8af30; docs/experiments.md 6.7); development
#                seeds from the next change on
#   seeds 91-110 the fifth report, run once (80a7ee6, the portable detector; docs/experiments.md
#                6.9); development seeds from the next change on
#   seeds 111-130 the sixth report, run once (the same method as the fifth; docs/experiments.md
#                6.10); development seeds from the next change on
#   seeds 131-150 the seventh report, run once (a blocked target moved in the start's sight;
#                docs/experiments.md 6.11); development seeds from the next change on
#   seeds 151-170 the eighth report, run once (a brake once begun flown to its end;
#                docs/experiments.md 6.12); development seeds from the next change on
#   seeds 171-190 the ninth report, run once (the yaw planner's watch on by default;
#                docs/experiments.md 6.13); development seeds since (6.14)
#   seeds 191-   the next report: raise the count; never run before a version is reported on them
# The ablation and the FoV-sharing baseline are needed at 1.0 m/s only. nowatch_*: MP-CDE without
# the yaw planner's watch (the paper's modes alone, the default up to the ninth report;
# modules/yaw_planner/README.md), watchknown_* the watch's looks at tracked neighbours alone,
# watchbound_* its looks bounded by the decision margin (watch_bound_by_margin); comfort_*: MP-CDE
# with the trajectory optimiser's comfort term (off by default; modules/traj_optimizer/README.md).
# Development at 1 m/s:  build/bin/mpcde batch sim/suites/generalisation.yaml --variant 'mpcde_v1.0/*' --seeds 1-10
# Report at 1 m/s:       build/bin/mpcde batch sim/suites/generalisation.yaml --variant '*_v1.0/*' --seeds FIRST-LAST (the report's)
name: generalisation
families: [crossing, converging, overtaking, corridor, circle, random]
seeds: {first: 1, count: 190}
variants:
  - {name: mpcde_v1.0, max_vel: 1.0}
  - {name: noyaw_v1.0, max_vel: 1.0, set: [modules.yaw_planner.planner=heading]}
  - name: share_fov_v1.0
    max_vel: 1.0
    set: [pilot=sharing, "latency_s={}", "modules={}", modules.traj_optimizer.neighbour_source=shared,
          modules.yaw_planner.planner=heading, comm.model=fov]
  - {name: mpcde_v0.5, max_vel: 0.5}
  - {name: mpcde_v2.0, max_vel: 2.0}
  - {name: nowatch_v1.0, max_vel: 1.0, set: [modules.yaw_planner.enable_watching=false]}
  - {name: nowatch_v2.0, max_vel: 2.0, set: [modules.yaw_planner.enable_watching=false]}
  - {name: watchknown_v1.0, max_vel: 1.0, set: [modules.yaw_planner.watch_empty_bearings=false]}
  - {name: comfort_v1.0, max_vel: 1.0, set: [modules.traj_optimizer.comfort_distance_m=1.5]}
  - {name: watchbound_v1.0, max_vel: 1.0, set: [modules.yaw_planner.watch_bound_by_margin=true]}
  - {name: watchbound_v2.0, max_vel: 2.0, set: [modules.yaw_planner.watch_bound_by_margin=true]}
