# Paper claim: recovery from initial pitch within +-pi/3 (1.047 rad). 1 m releases at rest with
# pitch from -1.4 to 1.4 rad in 0.2 rad steps (the ZYX singularity is at pi/2).
description: "claim: pitch within +-pi/3 (1 m release)"
base: ../scenarios/drop_default.yaml
mode: grid
axes:
  - {name: pitch, min: -1.4, max: 1.4, count: 15}
claims:
  - {name: "pitch within +-pi/3", axis: pitch, min: -1.0472, max: 1.0472, required_success: 0.9}
