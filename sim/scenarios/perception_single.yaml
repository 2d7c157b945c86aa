# Table III: one drone crosses a forest, 18 m to its goal; the observed area S_obs and success
# measure its active perception. sim/suites/active_perception.yaml varies density and method.
name: perception_single
seed: 1
pilot: mpcde
duration_s: 45
goal_tolerance_m: 0.5
world:
  bounds: {min: [-11, -7, 0], max: [11, 7, 3]}
  random_forest: {preset: medium, region: {min: [-7, -6], max: [7, 6]}}
drones:
  - {id: 1, start: [-9.0, 0.0, 1.2], yaw: 0.0, goal: [9.0, 0.0, 1.2]}
vehicle: {radius: 0.15, max_vel: 1.0, max_acc: 2.0, max_yaw_rate: 2.0}
camera: {hfov_deg: 85, vfov_deg: 58, width: 160, height: 120, max_range: 5.0, rate_hz: 15,
         rgb_rate_hz: 25, rgb_width: 320, rgb_height: 240}
comm: {model: denied}
latency_s: {detector: 0.045}
