# The hardware situation: the body estimate frozen at its release value until the first foot
# touches (frozen_estimate_scenario.yaml), over release heights 0.5-3 m.
description: "estimate frozen while airborne, by height"
base: frozen_estimate_scenario.yaml
mode: grid
axes:
  - {name: height, min: 0.5, max: 3.0, count: 6}
