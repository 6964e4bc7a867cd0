# Paper claim: recovery with horizontal velocity within +-1.5 m/s. Forward velocity at release
# from -3 to 3 m/s in 0.5 m/s steps, 1 m releases.
description: "claim: horizontal velocity within +-1.5 m/s (vx, 1 m release)"
base: ../scenarios/drop_default.yaml
mode: grid
axes:
  - {name: vx, min: -3.0, max: 3.0, count: 13}
claims:
  - {name: "vx within +-1.5 m/s", axis: vx, min: -1.5, max: 1.5, required_success: 0.9}
