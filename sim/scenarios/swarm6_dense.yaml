# Fig. 6: six drones cross a dense forest to the opposite side of a circle, with no
# communication between them. The swarm suite (sim/suites/swarm_speed.yaml) varies speed and method.
name: swarm6_dense
seed: 1
pilot: mpcde
duration_s: 60
goal_tolerance_m: 0.5
world:
  bounds: {min: [-12, -12, 0], max: [12, 12, 3]}
  random_forest: {preset: dense, region: {min: [-6, -6], max: [6, 6]}}
drones:
  - {id: 1, start: [9.0, 0.0, 1.2], yaw: 3.1416, goal: [-9.0, 0.0, 1.2]}
  - {id: 2, start: [4.5, 7.79, 1.2], yaw: -2.0944, goal: [-4.5, -7.79, 1.2]}
  - {id: 3, start: [-4.5, 7.79, 1.2], yaw: -1.0472, goal: [4.5, -7.79, 1.2]}
  - {id: 4, start: [-9.0, 0.0, 1.2], yaw: 0.0, goal: [9.0, 0.0, 1.2]}
  - {id: 5, start: [-4.5, -7.79, 1.2], yaw: 1.0472, goal: [4.5, 7.79, 1.2]}
  - {id: 6, start: [4.5, -7.79, 1.2], yaw: 2.0944, goal: [-4.5, 7.79, 1.2]}
vehicle: {radius: 0.15, max_vel: 1.0, max_acc: 2.0, max_yaw_rate: 2.0}
camera: {hfov_deg: 85, vfov_deg: 58, width: 160, height: 120, max_range: 5.0, rate_hz: 15,
         rgb_rate_hz: 25, rgb_width: 320, rgb_height: 240}
comm: {model: denied}
latency_s: {detector: 0.045}            # the paper's detector latency
