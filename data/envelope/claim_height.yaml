# Paper claim: recovery from drops up to 8 m (in simulation). Level releases at rest from 1 to
# 10 m, out to and past the claim. 4 s simulated covers the 1.4 s fall from 10 m and the settle.
description: "claim: height up to 8 m (level release at rest)"
base: ../scenarios/drop_default.yaml
mode: grid
axes:
  - {name: height, min: 1.0, max: 10.0, count: 10}
duration: 4.0
claims:
  - {name: "drops up to 8 m", axis: height, min: 0.0, max: 8.0, required_success: 0.9}
