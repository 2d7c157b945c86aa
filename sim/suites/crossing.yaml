# Fig. 10: two drones cross at the centre, goals 8 m from their starts, with and without yaw
# planning, at four crossing angles (drone 2's course relative to drone 1's; 180 = head-on).
# On a collision course the bearing to the other drone stays constant at (180 - angle) / 2: 60 and
# 90 degrees keep each drone outside the other's 85-degree field of view when the camera looks
# ahead, 120 and 180 degrees keep it inside. esdf_*: the full method with Eq. 1's d_free read as
# the paper writes it (the distance to obstacles; unknown space guarded by tau_s alone).
# kfslow_60deg: the full method with the tracker's plain KF tuned for slow flight (q = 0.1).
name: crossing
scenario: ../scenarios/cross_pair.yaml
seeds: {first: 1, count: 10}
variants:
  - {name: mpcde_60deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [-2.0, -3.464, 1.2], yaw: 1.0472, goal: [2.0, 3.464, 1.2]}]"]}
  - {name: noyaw_60deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [-2.0, -3.464, 1.2], yaw: 1.0472, goal: [2.0, 3.464, 1.2]}]", modules.yaw_planner.planner=heading]}
  - {name: mpcde_90deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [0.0, -4.0, 1.2], yaw: 1.5708, goal: [0.0, 4.0, 1.2]}]"]}
  - {name: noyaw_90deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [0.0, -4.0, 1.2], yaw: 1.5708, goal: [0.0, 4.0, 1.2]}]", modules.yaw_planner.planner=heading]}
  - {name: mpcde_120deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [2.0, -3.464, 1.2], yaw: 2.0944, goal: [-2.0, 3.464, 1.2]}]"]}
  - {name: noyaw_120deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [2.0, -3.464, 1.2], yaw: 2.0944, goal: [-2.0, 3.464, 1.2]}]", modules.yaw_planner.planner=heading]}
  - {name: mpcde_180deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [4.0, 0.0, 1.2], yaw: 3.1416, goal: [-4.0, 0.0, 1.2]}]"]}
  - {name: noyaw_180deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [4.0, 0.0, 1.2], yaw: 3.1416, goal: [-4.0, 0.0, 1.2]}]", modules.yaw_planner.planner=heading]}
  - {name: esdf_60deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [-2.0, -3.464, 1.2], yaw: 1.0472, goal: [2.0, 3.464, 1.2]}]", modules.yaw_planner.clearance=esdf]}
  - {name: esdf_90deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [0.0, -4.0, 1.2], yaw: 1.5708, goal: [0.0, 4.0, 1.2]}]", modules.yaw_planner.clearance=esdf]}
  - {name: kfslow_60deg, set: ["drones=[{id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}, {id: 2, start: [-2.0, -3.464, 1.2], yaw: 1.0472, goal: [2.0, 3.464, 1.2]}]", modules.tracker.adaptive_process_noise=false, modules.tracker.process_noise_psd=0.1]}
