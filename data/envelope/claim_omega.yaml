# Paper claim: recovery with initial angular velocity within +-0.5 rad/s. Swept on the pitch
# rate wy (the axis that rotates the trunk towards a nose-down or tail-down touchdown) from -1.5
# to 1.5 rad/s, 1 m releases.
description: "claim: angular velocity within +-0.5 rad/s (pitch rate, 1 m release)"
base: ../scenarios/drop_default.yaml
mode: grid
axes:
  - {name: wy, min: -1.5, max: 1.5, count: 13}
claims:
  - {name: "pitch rate within +-0.5 rad/s", axis: wy, min: -0.5, max: 0.5, required_success: 0.9}
