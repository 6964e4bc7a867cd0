# 2.5 m fall (v_z = -7 m/s), beyond Table 1; close to what the actuators can absorb
# (the paper's hardware limit: about 320 J, a touchdown speed below about 8.5 m/s).
description: high drop, v_z = -7 m/s
condition:
  rpy: [0.0, 0.0, 0.0]
  omega_B: [0.0, 0.0, 0.0]
  v_W: [0.0, 0.0, -7.0]
start: two_stage
