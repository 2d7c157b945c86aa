# mpcde-px4-bridge's module in the loop with the simulator's MAVLink test vehicle and quadrotor,
# over UDP on loopback: every path of the flight's state machine.
mpcde_add_test(px4_bridge_loop_test SOURCES px4_bridge_loop_test.cpp LIBS mpcde_px4_bridge mpcde_sim_dynamics)
