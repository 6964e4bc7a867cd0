# Dense 1-D sweep inside the paper's claim on wx (-0.5 .. 0.5, 21 points, 1 m release at rest
# unless the axis is the height): the per-axis success rate up to the claimed limit, in the
# plan latency mode that releases each plan after its own solve's CPU time.
description: "axis: roll rate within +-0.5 rad/s"
base: ../scenarios/drop_default.yaml
mode: grid
latency_mode: solve_cpu
axes:
  - {name: wx, min: -0.5, max: 0.5, count: 21}
duration: 2.0
claims:
  - {name: "roll rate within +-0.5 rad/s", axis: wx, min: -0.5, max: 0.5, required_success: 0.99}
