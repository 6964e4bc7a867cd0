# The joint-PD landing baseline of `landkit drop --controller pd` (plant::PdHoldController):
# every joint held at a landing crouch by a stiff, well-damped PD evaluated by the motor board
# at the physics rate; zero feedforward, no planning, no balance. It is the controller a user
# would write first, and every landing is set beside it.
#
# Gains (per joint type ab/ad, hip, knee), chosen on ODE drops of this crouch (lowest foot
# 0.5 m above the ground, 1 kHz world, 500 Hz control): Kp 25-80 with Kd 1-2 bounced and pitched
# the trunk (up to 38 deg; slips > 3 cm at the MIT recovery gains Kp 80 / Kd 1-2); Kd 4 damped
# the touchdown (tilt < 1 deg at 0.5 and 1.0 m with Kp 40). Kp 40 sits between the MIT
# jump-landing (25) and recovery (80) stiffness. Same values as plant::PdHoldOptions' defaults.
q_target: [0.0, -0.8, 1.6]   # rad, the crouch the landing NLP's initial guess uses
kp: [40.0, 40.0, 40.0]       # N m / rad
kd: [4.0, 4.0, 4.0]          # N m s / rad
