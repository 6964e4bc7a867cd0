# Landing NLP options (solvers/landing_nlp.h LandingNlpOptions). Strict: every key required.
# Values: the author's final formulation (the paper and its code, see solvers/landing_nlp.h)
# unless noted.
dt: [0.05, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02, 0.02,
     0.02, 0.05, 0.05, 0.1, 0.2]     # s, N - 1 = 20 intervals, 0.75 s horizon
transcription: trapezoidal_full     # forward_euler (the paper's) | trapezoidal | trapezoidal_full
                                    # (measured: same convergence, 20x smaller orientation error)
kinematics: true                    # false = stage 1 (no joint angles, FK, torque, joint limits)
scale_forces: true                  # optimize f / (m g / 4) (measured to remove restorations)
knee_constraint: true               # knee height >= knee_min_height (not the author's NLP; her
                                    # validity rule knee >= -2.5 cm rejected most plans without it)
knee_min_height: 0.0                # m
complementarity_eps: 1.0e-3         # N m, f_z c_z <= eps
no_slip_eps: 1.0e-3                 # N m, |f_z (c_{k+1} - c_k)| <= eps per axis
mu: 0.75
pyramid_factor: 0.71                # |f_x|, |f_y| <= pyramid_factor * mu * f_z
l_max: 0.4                          # m, hip-to-foot length limit
l_td: 0.35                          # m, nominal leg length at the expected touchdown
fk_tolerance: 0.01                  # m, foot vs forward kinematics per axis
z_min: 0.075                        # m, COM height at knots 2..N
pitch_max: 1.45                     # rad, |pitch| at knots 2..N (ZYX singularity at pi/2)
terminal_z_min: 0.15                # m
terminal_roll_pitch_max: 0.1        # rad
terminal_omega_max: 0.5             # rad/s per component
z_ref: 0.25                         # m, terminal height reference
weight_z: 100.0
weight_roll_pitch: 10.0
weight_omega: 10.0
weight_velocity: 10.0
weight_omega_running: 0.0           # running cost w dt_k |omega_k|^2, k = 1..N-2 (0 = off)
weight_force_rate: 0.0             # w sum_k |ft_{k+1} - ft_k|^2, ft = f / (m g / 4) (0 = off)
objective: terminal                 # terminal (the author's terminal-only cost; running weights
                                    # ignored) | regularized (+ the running terms below: isolated
                                    # optima, 96/100 ok vs 94/100 on Table 1, but the nose-down
                                    # drop ends in knee contact in closed loop)
weight_foot: 1.0                    # running foot placement w dt_k |c_xy - n_xy|^2, n fixed in
                                    # the world: COM x, y at the expected touchdown + hip + l_td
                                    # tan(slope atan(v_h / |v_z|)) in the heading frame
foot_slope_front: 0.7               # foot angle / velocity angle of the nominal, front legs
foot_slope_hind: 0.5                # hind legs
weight_force_effort: 1.0e-2         # running w dt_k |ft_k - (0, 0, s)|^2 (scaled forces)
force_effort_fz_share: 1.0          # s: f_z reference in shares of m g / 4 (0 = plain effort,
                                    # 1 = rewards every stance leg staying loaded)
weight_joint: 1.0e-2                # running w dt_k |q_k - crouch_q|^2
weight_load_share: 0.0              # running w dt_k sum_l (ft_z,l - mean_l ft_z)^2 (even load share)
initial_feet: world_vertical        # world_vertical (l_td straight down: rolls ~60 deg infeasible)
                                    # | body_frame (l_td along the body -z below the hips: rolls of
                                    # 60 deg converge; measured 8/10 vs 10/10 ok on Table 1)
heading_frame: true                 # solve with the initial yaw removed (yaw-invariant problem)
free_initial_feet: true             # knot-0 feet free within the legs' reach (false: fixed at the
                                    # initial_feet nominal; ~1 rad rolls/pitches then infeasible)
stage1_complementarity_eps: 1.0e-2  # N m, two-stage: stage 1 eps (relax-then-tighten; 0 = off;
                                    # measured: 55 vs 69 iterations, more plans clean)
guess_joint_angles: crouch          # crouch | ik (crouch measured better single-stage)
crouch_q: [0.0, -0.8, 1.6]          # rad, ab/ad, hip, knee
box: box_hand_tuned.yaml            # relative to this file
