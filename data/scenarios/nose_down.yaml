# Nose-down drop (+pitch = nose down with ZYX angles, y to the left): front legs land first.
description: nose-down pitch 0.5 rad, v_z = -3 m/s
condition:
  rpy: [0.0, 0.5, 0.0]
  omega_B: [0.0, 0.0, 0.0]
  v_W: [0.0, 0.0, -3.0]
start: two_stage
