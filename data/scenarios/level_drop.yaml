# Level drop at 3 m/s (about a 0.46 m free fall): all four feet land together.
description: level drop, v_z = -3 m/s
condition:
  rpy: [0.0, 0.0, 0.0]        # rad, roll pitch yaw (ZYX)
  omega_B: [0.0, 0.0, 0.0]    # rad/s, body frame
  v_W: [0.0, 0.0, -3.0]       # m/s, world frame
start: two_stage
