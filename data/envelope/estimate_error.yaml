# Success against the state-estimate error level (analyses/estimate_error.h: level 1 = biases
# 0.05 rad, 0.1 rad/s, 0.2 m/s and noise 0.01 rad, 0.05 rad/s, 0.05 m/s per component), 1 m
# level releases.
description: "state-estimate error level (1 m release)"
base: ../scenarios/drop_default.yaml
mode: grid
axes:
  - {name: estimate_error, min: 0.0, max: 4.0, count: 9}
