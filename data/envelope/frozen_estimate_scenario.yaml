# Base drop scenario of frozen_estimate.yaml: the 1 m level drop with the controller's body
# estimate held at its release value until the first foot contact (no bias or noise on top).
description: 1 m level drop, estimate frozen while airborne
initial:
  height: 1.0
  rpy: [0.0, 0.0, 0.0]
  omega_B: [0.0, 0.0, 0.0]
  v_W: [0.0, 0.0, 0.0]
  joint_angles: [0.0, -0.8, 1.6]
world:
  friction: 0.75
  time_step: 0.001
controller:
  type: landing
  rate: 500
duration: 2.0
estimate_error:
  level: 0.0
  freeze_airborne: true
