# The paper's Table 1 as it defines it: the ranges of the landing NLP's input z, the falling
# condition at touchdown (roll +-pi/4, pitch +-pi/3, yaw +-pi/2, body rates +-1 rad/s,
# vx, vy +-1.5 m/s, vz -6..-2 m/s), sampled jointly. Each drop releases the robot at rest
# vertically from vz^2 / (2 g) = 0.2-1.8 m with the attitude a ballistic flight turns into the
# sampled one (analyses/envelope_spec.h, conditions: touchdown). table1.yaml instead samples
# the attitude and rates at release from 0.5-3 m, which reaches up to 7.7 m/s and, with the
# rates acting over the whole flight, touchdown tilts beyond 1.2 rad.
description: "Table 1 jointly, conditions at touchdown"
base: ../scenarios/drop_default.yaml
mode: random
samples: 500
conditions: touchdown
latency_mode: solve_cpu
controllers: [landing, pd]
axes:
  - {name: roll, min: -0.7854, max: 0.7854}
  - {name: pitch, min: -1.0472, max: 1.0472}
  - {name: yaw, min: -1.5708, max: 1.5708}
  - {name: wx, min: -1.0, max: 1.0}
  - {name: wy, min: -1.0, max: 1.0}
  - {name: wz, min: -1.0, max: 1.0}
  - {name: vx, min: -1.5, max: 1.5}
  - {name: vy, min: -1.5, max: 1.5}
  - {name: vz, min: -6.0, max: -2.0}
duration: 3.0
claims:
  - {name: "Table 1 jointly (at touchdown)", axis: vz, min: -6.0, max: -2.0, required_success: 0.95}
  - {name: "roll within +-pi/6 (Table 1 sample)", axis: roll, min: -0.5236, max: 0.5236, required_success: 0.9}
  - {name: "pitch within +-pi/3 (Table 1 sample)", axis: pitch, min: -1.0472, max: 1.0472, required_success: 0.9}
