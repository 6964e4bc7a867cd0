# Kinematic box of the foot relative to its SRBM hip (solvers/landing_nlp.h BoxParams).
# Provenance: the author's hand-tuned values (se-hwan/landing-controller, kin_box_limits and the
# KNITRO landing problem; b_max_y = 0.25, the hand-tuned value this project started from). Widening per axis:
# b = b_max * min(|v|, v_max) / v_max with v the initial body-frame COM velocity.
b_max_x: 0.15          # m
b_max_y: 0.25          # m
v_max: 2.0             # m/s
velocity_adaptive: true
x_half: 0.125          # m, |p_rel,x| <= x_half + b_x
y_outboard: 0.10       # m, outboard limit before widening
y_inboard: 0.05        # m, inboard limit
z_min: -0.4            # m
z_max: -0.075          # m
