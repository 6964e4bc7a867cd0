# Rolled and drifting sideways, inside the paper's Table 1 ranges of initial conditions.
description: roll 0.5 rad, v_y = 1.0 m/s, v_z = -4 m/s, spinning about x
condition:
  rpy: [0.5, 0.0, 0.3]
  omega_B: [0.8, 0.0, 0.0]
  v_W: [0.0, 1.0, -4.0]
start: two_stage
