# Dense 1-D sweep inside the paper's claim on height (0.5 .. 3.0, 26 points, 1 m release at rest
# unless the axis is the height): the per-axis success rate up to the claimed limit, in the
# plan latency mode that releases each plan after its own solve's CPU time.
description: "axis: heights 0.5 to 3 m"
base: ../scenarios/drop_default.yaml
mode: grid
latency_mode: solve_cpu
axes:
  - {name: height, min: 0.5, max: 3.0, count: 26}
duration: 3.0
claims:
  - {name: "heights 0.5 to 3 m", axis: height, min: 0.5, max: 3.0, required_success: 0.99}
