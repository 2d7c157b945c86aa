# Fig. 12: four drones cross from origin-symmetric starts to the mirrored corners at 1 m/s through
# a forest, with no communication; seeds 1-3 are the three obstacle layouts. Plot a run's minimum
# distances and yaws with `mpcde-log analyze`.
name: cross4
seed: 1
pilot: mpcde
duration_s: 40
goal_tolerance_m: 0.5
world:
  bounds: {min: [-9, -9, 0], max: [9, 9, 3]}
  random_forest: {preset: medium, region: {min: [-5, -5], max: [5, 5]}}
drones:
  - {id: 1, start: [-6.0, -6.0, 1.2], yaw: 0.7854, goal: [6.0, 6.0, 1.2]}
  - {id: 2, start: [6.0, -6.0, 1.2], yaw: 2.3562, goal: [-6.0, 6.0, 1.2]}
  - {id: 3, start: [6.0, 6.0, 1.2], yaw: -2.3562, goal: [-6.0, -6.0, 1.2]}
  - {id: 4, start: [-6.0, 6.0, 1.2], yaw: -0.7854, goal: [6.0, -6.0, 1.2]}
vehicle: {radius: 0.15, max_vel: 1.0, max_acc: 2.0, max_yaw_rate: 2.0}
camera: {hfov_deg: 85, vfov_deg: 58, width: 160, height: 120, max_range: 5.0, rate_hz: 15,
         rgb_rate_hz: 25, rgb_width: 320, rgb_height: 240}
comm: {model: denied}
latency_s: {detector: 0.045}
