# axis_vy.yaml in the earlier world with contact ERP 0.2 (drop_contact_erp02.yaml): measurement of
# the v_y slips' dependence on the ODE soft contact (reports/envelope.md).
# Dense 1-D sweep inside the paper's claim on vy (-1.5 .. 1.5, 31 points, 1 m release at rest
# unless the axis is the height): the per-axis success rate up to the claimed limit, in the
# plan latency mode that releases each plan after its own solve's CPU time.
description: "axis: vy within +-1.5 m/s"
base: ../scenarios/drop_contact_erp02.yaml
mode: grid
latency_mode: solve_cpu
axes:
  - {name: vy, min: -1.5, max: 1.5, count: 31}
duration: 2.0
claims:
  - {name: "vy within +-1.5 m/s", axis: vy, min: -1.5, max: 1.5, required_success: 0.99}
