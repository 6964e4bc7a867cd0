# Real-time landing controller (solvers/control/landing_controller.h LandingControllerOptions) and its
# Ipopt plan source. Strict: every key required, unknown keys are errors.
control_rate: 500.0             # Hz (MIT controller rate); 1000 works too
airborne:                       # joint PD while falling, per joint type (ab/ad, hip, knee)
  kp: [25.0, 25.0, 25.0]        # N m/rad, MIT jump-landing gains
  kd: [1.5, 1.5, 1.5]           # N m s/rad
  q: [0.0, -0.8, 1.6]           # rad, landing crouch before a plan exists
  plan_pose_blend: [1.0, 1.0, 1.0]  # goal with a plan: crouch + blend (plan touchdown pose - crouch)
  roll_compensation: 0.0        # ab/ad goals + gain x (plan touchdown roll - measured roll), [0, 2]
  pitch_compensation: 0.0       # hip goals - gain x (plan touchdown pitch - measured pitch), [0, 2]
  target_max_velocity: 8.0      # rad/s, PD target profile (keeps flight tracking errors small
  target_max_acceleration: 100.0  # rad/s^2  so the touchdown detector does not fire early)
planning:
  replan_period: 0.1            # s, ≈10 Hz as in the paper
  request_timeout: 1.0          # s, unanswered requests are abandoned and re-issued (paper: 0.3 s;
                                # measured here: one solve takes 0.2-1.5 s of CPU, and with the
                                # plan released after its CPU time a 0.3 s timeout cancelled every
                                # solve longer than that: no plan at all from 3 m)
  predict_touchdown: true       # request for the ballistically predicted touchdown state (the NLP's z;
                                # false: the estimate now, which a plan takes as the touchdown state)
  replan_tolerance: 0.05        #   and re-plan only when it moved by more (m/s, rad, rad/s)
  skip_late_replans: true       # no re-plan whose answer (at the last latency) comes after the predicted touchdown
  predict_leg_swing: true       # request for the attitude the legs' swing to the touchdown pose gives
  # The plan latency is not a controller setting: the controller polls its plan channel and
  # uses a plan when it arrives. Simulations choose it (drop scenario controller.latency_mode).
  inject_failure_after: -1      # tests: request index from which solves fail; -1 never
touchdown:
  detection: momentum           # momentum | joint_velocity (the paper's) | foot_height | either
  force_threshold: 40.0         # N, momentum observer's estimated foot f_z
  observer_gain: 150.0          # 1/s, momentum observer gain
  qd_threshold: 4.0             # rad/s on |qd - qd_des| of any joint of a leg (joint_velocity)
  foot_height: 0.01             # m above ground_height (foot_height / either only)
  ground_height: 0.0            # m (foot_height / either only)
  arm_time: 0.03                # s after reset before the detector is armed
  detection_delay: 0.0          # s added to the aligned plan time at touchdown
stance:
  stand_height: 0.25            # m above the ground estimate in the final phase (NLP z_ref)
  stand_ramp_time: 0.5          # s
  force_feedback: true          # stance: plan forces + the body tasks' PD wrench on the tracking
                                # error, distributed (measured: needed for the 30 deg nose-down drop)
  early_contact: false          # true: a leg detected down before the plan's contact for it joins the
                                # stance (measured worse: reports/closed_loop.md)
  stand_over_feet: true         # final phase: the stand target moves over the stance feet's centroid
                                # (false: it stays at the plan's last body position)
  stand_shift_time: 0.2         # s for that move (a smoothstep)
  plan_over_feet: true          # stance: the plan's body path shifted by the measured feet's mean offset
                                # from the plan's feet (false: the plan as aligned at touchdown)
  reacquire_contact: false      # true: a stance leg lifted off the ground (foot > reacquire_height above the
                                # ground estimate, no observed force) reaches down for it again (measured
                                # worse: table1_touchdown 168 / 500 ok against 190, with the MPC 150 against 201)
  reacquire_height: 0.02        # m
  max_wbc_failures: 10          # consecutive invalid WBC outputs before the fallback PD
  no_plan_action: stand         # touchdown without a feasible plan: stand (plan-free WBC landing:
                                # detected feet in stance, stop the fall, level, stand up) | fallback_pd
  stop_height: 0.17             # m, body above the ground estimate where the plan-free stop ends
  stop_min_time: 0.08           # s, shortest plan-free stop
  ignore_plan_at_touchdown: false  # experiment: every touchdown lands plan-free
  mpc:                          # stance / final forces from a short-horizon convex MPC (stance_mpc.h)
    enabled: true               # false: plan forces + the split PD feedback wrench (the paper's), and the
                                # final phase's wrench split (measured: reports/closed_loop.md section 8)
    during_plan: true           # also while tracking the plan (false: final phase / plan-free landing only)
    period: 0.01                # s between solves
    horizon_steps: 10           # steps of dt
    dt: 0.03                    # s
    blocks: 3                   # force blocks over the horizon (first block = first step)
    weight_attitude: [20.0, 20.0, 5.0]          # rotation vector, per world axis
    weight_position: [10.0, 10.0, 50.0]         # m
    weight_angular_velocity: [1.0, 1.0, 0.5]    # rad/s
    weight_velocity: [2.0, 2.0, 2.0]            # m/s
    force_weight: 1.0e-5        # 1/N^2, pull towards the plan's forces (final: m g shared)
    mu: 0.4                     # friction pyramid of the MPC's forces (0.5, the plans' margin, slid more
                                # and ended the 1 m roll 0.3 drop on the belly)
    fz_min: 0.0                 # N
    fz_max: 1000.0              # N per foot
    impact:                     # for `time` s after a touchdown faster than min_sink_speed, a horizon
      time: 0.05                # with short first steps (0: off)
      min_sink_speed: 6.0       # m/s, trunk -v_z at touchdown (Table 1 ends at 6)
      horizon_steps: 12         # first_steps of first_dt, then steps of dt
      first_steps: 3
      first_dt: 0.01            # s
wbc:                            # solvers/wbc.h WbcOptions (Cheetah-Software WBIC values)
  body_position: {kp: 100.0, kd: 10.0}
  body_orientation: {kp: 100.0, kd: 10.0}
  swing_foot: {kp: 500.0, kd: 10.0}
  weight_floating_base: 0.1
  weight_force: 1.0
  mu: 0.75                      # the NLP's friction coefficient (the paper's)
  fz_max: 1500.0                # N per foot
  pinv_threshold: 1.0e-3
  joint_kp: [3.0, 3.0, 3.0]
  joint_kd: [1.0, 0.2, 0.2]
fallback:                       # PD landing pose (plant/pd_controller.h defaults, ODE-tuned)
  q: [0.0, -0.8, 1.6]
  kp: [40.0, 40.0, 40.0]
  kd: [4.0, 4.0, 4.0]
event_capacity: 4096
planner:
  nlp: ../nlp/default.yaml      # relative to this file
  knee_min_height: 0.04         # m, replaces the NLP file's knee bound (it bounds the knee joint
                                # centre; the world's knee sphere is KR, so KR + ~2 cm;
                                # measured: 0.0 let a hind knee touch in the 30 deg nose-down drop)
  # (the bound acts only with the NLP file's knee_constraint: true)
  knee_angle_min: 0.5           # rad, lower knee bound of the plans (raises the robot's 0 = straight;
                                # measured: 0 let a 2.5 m drop land on straight hind legs and flip;
                                # Table 1 at touchdown, 200 drops: 0 / 0.35 / 0.5 / 0.65 -> 58 / 71 / 84 / 77 ok)
  mu: 0.5                       # friction coefficient of the plans, replaces the NLP file's 0.75 (the
                                # ground's): plans at the 0.75 pyramid limit slid on landing (1 m drop,
                                # v_y 1 m/s: 5.0 cm vs 0.7 cm; the v_y axis 12/31 vs 26/31 ok)
  cold_start: two_stage         # without a previous plan (the measured reliable recipe)
  warm_start: true              # re-plans warm-start from the last released plan
  cold_retry_after_warm_failure: true
  warm_start_network: ../warmstart/warmstart.mlp  # weights file (relative to this file) of the
                                # warm-start network; "" = none
  warm_start_network_use: first # the network starts the first plan of a fall (a failed network start is
                                # retried with cold_start); after_cold_failure: it only retries a first
                                # plan whose cold_start failed. Measured on Table 1 at touchdown (500
                                # drops, solve_cpu, reports/closed_loop.md section 9): with the stance
                                # over the measured feet, first 283 ok against 250 (first plans 0.05
                                # against 0.21 s wall median); with a 5 ms fixed latency the network's
                                # optimum still lands fewer (327 against 346), hence cold_after_network
  cold_after_network: true      # the re-plan after a network-start plan is solved with cold_start first
                                # (warm from the network's plan only if that fails): 296 against 283 ok
  first_attempt_max_iter: 80    # Ipopt max_iter per stage of a first plan's first start when a second
                                # (the network's or cold_start) follows its failure; 0 = no cap.
                                # Measured (reports/warmstart.md): no cold first plan that converged
                                # needed more (100 Table 1 touchdown conditions); a cold recipe that
                                # fails runs stage 2 to max_iter (~320 iterations, 1.4-2.5 s CPU)
                                # before the network; capped it hands over after <= 160. Table 1 at
                                # touchdown, 500 drops, solve_cpu: no cap 50, 45 drops without a plan
                                # (191, 189 ok); 80: 45, 37, 37 (183, 195, 196 ok); 40: 42, 41 (192, 186)
  # Per solve call. With a simulated fixed or CPU-time latency the wall budget must not bind: a
  # solve cut by the wall clock is not reproducible (max_iter is). Measured on a loaded 2-core
  # machine: cold two-stage solves took 1.0-2.0 s wall and one hit a 2 s budget. On hardware
  # set it near request_timeout (0.3 s).
  wall_time_budget: 10.0        # s
  max_iter: 300
  nlp_solver: ipopt             # ipopt (Ipopt 3.11, the reference) | ipm (landkit's own
                                # interior-point solver: reports/ipm_benchmark.md)
  mu_strategy: adaptive         # Ipopt's mu rule for the cold first plan (warm re-plans always
                                # use monotone mu). Not the offline default (monotone: more
                                # plans ok, solve_benchmark.md): in closed loop (100 Table 1
                                # drops, solve_cpu) monotone left 56 drops without a plan
                                # before touchdown against 9 (reports/closed_loop.md)
