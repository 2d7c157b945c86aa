# Fig. 10: two drones, each 8 m from start to goal, cross at the centre with no communication.
# sim/suites/crossing.yaml varies the crossing angle (drone 2's course relative to drone 1's:
# 180 degrees is head-on) and switches yaw planning off. Here: 90 degrees.
name: cross_pair
seed: 1
pilot: mpcde
duration_s: 25
goal_tolerance_m: 0.5
world:
  bounds: {min: [-7, -7, 0], max: [7, 7, 3]}
  random_forest: {preset: sparse, region: {min: [-5, -5], max: [5, 5]}}
drones:
  - {id: 1, start: [-4.0, 0.0, 1.2], yaw: 0.0, goal: [4.0, 0.0, 1.2]}
  - {id: 2, start: [0.0, -4.0, 1.2], yaw: 1.5708, goal: [0.0, 4.0, 1.2]}
vehicle: {radius: 0.15, max_vel: 1.0, max_acc: 2.0, max_yaw_rate: 2.0}
camera: {hfov_deg: 85, vfov_deg: 58, width: 160, height: 120, max_range: 5.0, rate_hz: 15,
         rgb_rate_hz: 25, rgb_width: 320, rgb_height: 240}
comm: {model: denied}
latency_s: {detector: 0.045}
