# Dense 1-D sweep inside the paper's claim on pitch (-1.0472 .. 1.0472, 41 points, 1 m release at rest
# unless the axis is the height): the per-axis success rate up to the claimed limit, in the
# plan latency mode that releases each plan after its own solve's CPU time.
description: "axis: pitch within +-pi/3"
base: ../scenarios/drop_default.yaml
mode: grid
latency_mode: solve_cpu
axes:
  - {name: pitch, min: -1.0472, max: 1.0472, count: 41}
duration: 2.0
claims:
  - {name: "pitch within +-pi/3", axis: pitch, min: -1.0472, max: 1.0472, required_success: 0.99}
