# The default 1 m level drop (drop_default.yaml) in the earlier world: the ODE soft contact's
# ERP 0.2 instead of the world default 0.8 (format: analyses/drop_config.h). Measurement only:
# reports/envelope.md compares the axes in both worlds (with 0.2, landing feet slide sideways
# at |f_t| / f_z = 0.32-0.47 although mu = 0.75).
# The default `landkit drop`: a 1 m level drop from rest.
# The robot is released at rest with its lowest foot 1 m above the ground, legs in the landing
# crouch, so v_z comes from the fall: touchdown after sqrt(2 h / g) = 0.45 s at
# v_z = -sqrt(2 g h) = -4.43 m/s (inside Table 1's [-6, -2] m/s). Starting in the air rather
# than at touchdown gives the landing controller its flight time to plan (≈10 Hz requests,
# 100 ms latency: controller.latency_mode, analyses/plan_latency.h); the PD baseline is
# indifferent to it.
description: 1 m level drop from rest, contact ERP 0.2 (the earlier world)
initial:
  height: 1.0                      # m, lowest foot sphere bottom above the ground
  rpy: [0.0, 0.0, 0.0]             # rad, ZYX
  omega_B: [0.0, 0.0, 0.0]         # rad/s, body frame
  v_W: [0.0, 0.0, 0.0]             # m/s, world frame
  joint_angles: [0.0, -0.8, 1.6]   # rad, ab/ad hip knee (every leg), at rest
world:
  friction: 0.75                   # the paper's value
  time_step: 0.001                 # s, 1 kHz dWorldStep (MIT simulator rate)
  contact_erp: 0.2                 # soft contact: k = ERP / (h CFM) = 2e7 N/m, c = (1 - ERP) / CFM = 8e4 N s/m
  contact_cfm: 1.0e-5              # (the default 0.8 / 1e-5: 8e7 N/m, 2e4 N s/m)
controller:
  type: landing                    # landing | pd (the joint-PD baseline)
  rate: 500                        # Hz, MIT controller rate
duration: 2.0                      # s simulated: flight 0.45 s, then 1.55 s to settle
