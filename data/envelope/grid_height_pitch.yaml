# 2-D envelope: release height x initial pitch (8 x 9 grid), level otherwise, at rest.
description: "height x pitch grid"
base: ../scenarios/drop_default.yaml
mode: grid
axes:
  - {name: height, min: 0.5, max: 4.0, count: 8}
  - {name: pitch, min: -1.2, max: 1.2, count: 9}
duration: 3.0
