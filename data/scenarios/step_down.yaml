# Slow step-down, beyond Table 1 (v_z in [-6, -2] there): about a 1.3 cm fall.
description: step down, v_z = -0.5 m/s
condition:
  rpy: [0.0, 0.0, 0.0]
  omega_B: [0.0, 0.0, 0.0]
  v_W: [0.0, 0.0, -0.5]
start: two_stage
