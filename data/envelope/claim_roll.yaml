# Paper claim: recovery from initial roll within +-pi/6 (0.524 rad). 1 m releases at rest with
# roll from -1.0 to 1.0 rad in 0.2 rad steps.
description: "claim: roll within +-pi/6 (1 m release)"
base: ../scenarios/drop_default.yaml
mode: grid
axes:
  - {name: roll, min: -1.0, max: 1.0, count: 11}
claims:
  - {name: "roll within +-pi/6", axis: roll, min: -0.5236, max: 0.5236, required_success: 0.9}
