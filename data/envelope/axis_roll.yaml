# Dense 1-D sweep inside the paper's claim on roll (-0.5236 .. 0.5236, 41 points, 1 m release at rest
# unless the axis is the height): the per-axis success rate up to the claimed limit, in the
# plan latency mode that releases each plan after its own solve's CPU time.
description: "axis: roll within +-pi/6"
base: ../scenarios/drop_default.yaml
mode: grid
latency_mode: solve_cpu
axes:
  - {name: roll, min: -0.5236, max: 0.5236, count: 41}
duration: 2.0
claims:
  - {name: "roll within +-pi/6", axis: roll, min: -0.5236, max: 0.5236, required_success: 0.99}
