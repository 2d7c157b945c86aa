# One drone, no obstacles: the smallest end-to-end run (tests, first steps).
name: single_open
seed: 1
duration_s: 20
world:
  bounds: {min: [-5, -5, 0], max: [15, 5, 3]}
drones:
  - {id: 1, start: [0, 0, 1.2], yaw: 0.0, goal: [10, 0, 1.2]}
