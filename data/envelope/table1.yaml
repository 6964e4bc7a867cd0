# The paper's Table 1 ranges jointly, as a seeded random sample: roll +-pi/4, pitch +-pi/3,
# yaw +-pi/2, body rates +-1 rad/s, vx, vy +-1.5 m/s, released at rest in the vertical from
# 0.5-3 m (touchdown at 3.1-7.7 m/s, close to Table 1's v_z in [-6, -2] m/s). 3 s simulated.
description: "Table 1 jointly (heights 0.5-3 m)"
base: ../scenarios/drop_default.yaml
mode: random
samples: 500
axes:
  - {name: height, min: 0.5, max: 3.0}
  - {name: roll, min: -0.7854, max: 0.7854}
  - {name: pitch, min: -1.0472, max: 1.0472}
  - {name: yaw, min: -1.5708, max: 1.5708}
  - {name: wx, min: -1.0, max: 1.0}
  - {name: wy, min: -1.0, max: 1.0}
  - {name: wz, min: -1.0, max: 1.0}
  - {name: vx, min: -1.5, max: 1.5}
  - {name: vy, min: -1.5, max: 1.5}
duration: 3.0
claims:
  - {name: "pitch within +-pi/3 (Table 1 sample)", axis: pitch, min: -1.0472, max: 1.0472, required_success: 0.9}
  - {name: "roll within +-pi/6 (Table 1 sample)", axis: roll, min: -0.5236, max: 0.5236, required_success: 0.9}
