# Two drones crossing at right angles past a pillar and a wall (the format's reference example).
name: cross2
seed: 1
duration_s: 60
goal_tolerance_m: 0.5
world:
  bounds: {min: [-15, -10, 0], max: [15, 10, 3]}
  obstacles:
    - {type: cylinder, center: [0, 1.5], radius: 0.4}
    - {type: box, center: [4, -2], size: [0.4, 3.0], yaw: 0.3}
  random_forest: {count: 40, radius: [0.2, 0.4], min_gap: 1.0,
                  region: {min: [-8, -8], max: [8, 8]}}
drones:
  - {id: 1, start: [-10, 0, 1.2], yaw: 0.0, goal: [10, 0, 1.2]}
  - {id: 2, start: [0, -8, 1.2], yaw: 1.57, goal: [0, 8, 1.2]}
vehicle: {radius: 0.15, max_vel: 1.0, max_acc: 2.0, max_yaw_rate: 2.0}
camera: {hfov_deg: 85, vfov_deg: 58, width: 160, height: 120, max_range: 5.0, rate_hz: 15}
comm: {model: denied}
