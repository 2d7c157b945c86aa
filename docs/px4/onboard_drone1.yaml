# procman deputy config for the onboard computer of drone 1 flying a PX4 vehicle (docs/px4.md).
# Run from the mpcde checkout: build/bin/mpcde-deputy --config docs/px4/onboard_drone1.yaml
# The camera driver that publishes DEPTH and RGB on this bus (stamped in the vehicle's clock, as
# ODOMETRY is) is the one process mpcde does not ship: add it as the first command.
deputy: drone1
log_dir: logs/onboard/drone1
commands:
  - name: px4_bridge
    exec: build/bin/mpcde-px4-bridge
    # The flight controller on the companion's serial port (TELEM2 at 921600 baud); for PX4 SITL
    # use "udp://:14540" (PX4 sends its offboard link there).
    args: ["--drone", "1", "--mavlink", "serial:/dev/ttyAMA0:921600"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0"}
    group: flight
    start_order: 0
    liveness: {channel: STATUS_PX4_BRIDGE, timeout_s: 5}
  - name: depth_mapper
    exec: build/bin/mpcde-depth-mapper
    args: ["--drone", "1"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0"}
    group: perception
    start_order: 10
    liveness: {channel: STATUS_DEPTH_MAPPER, timeout_s: 5}
  - name: detector
    exec: build/bin/mpcde-detector
    args: ["--drone", "1"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0"}
    group: perception
    start_order: 10
    liveness: {channel: STATUS_DETECTOR, timeout_s: 5}
  - name: tracker
    exec: build/bin/mpcde-tracker
    args: ["--drone", "1"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0"}
    group: perception
    start_order: 20
    liveness: {channel: STATUS_TRACKER, timeout_s: 5}
  - name: yaw_planner
    exec: build/bin/mpcde-yaw-planner
    args: ["--drone", "1"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0"}
    group: planning
    start_order: 30
    liveness: {channel: STATUS_YAW_PLANNER, timeout_s: 5}
  - name: traj_optimizer
    exec: build/bin/mpcde-traj-optimizer
    args: ["--drone", "1"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0"}
    group: planning
    start_order: 30
    liveness: {channel: STATUS_TRAJ_OPTIMIZER, timeout_s: 5}
  - name: flight_bridge
    exec: build/bin/mpcde-flight-bridge
    args: ["--drone", "1"]
    env: {LCM_DEFAULT_URL: "udpm://239.255.76.67:7671?ttl=0"}
    group: planning
    start_order: 40
    liveness: {channel: STATUS_FLIGHT_BRIDGE, timeout_s: 5}
