# Mini Cheetah: everything the URDF cannot hold. SI units (rad, N m, kg m^2, V, ohm).
# Loaded strictly by plant::LoadRobotModel (unknown or missing keys are errors).
# Provenance of every number: README.md in this directory.

gravity: 9.81  # m/s^2, along -z of the world

motor:  # the same motor type on all 12 joints
  kt: 0.05               # N m / A (flux linkage x pole pairs, as in the MIT simulator)
  resistance: 0.173      # ohm
  battery_voltage: 24.0  # V
  max_torque: 3.0        # N m, motor side

# Per joint type, identical for the four legs. torque_limit is the motor board clamp at the
# joint and must equal the URDF <limit effort>; motor_torque_limit is motor side (x gear_ratio
# gives the physical joint limit 18 / 18 / 28 N m). rotor_inertia is about the rotor spin axis.
actuators:
  abad:
    gear_ratio: 6.0
    rotor_inertia: 63.0e-6
    torque_limit: 17.0
    motor_torque_limit: 3.0
    damping: 0.01       # N m s / rad
    dry_friction: 0.2   # N m
  hip:
    gear_ratio: 6.0
    rotor_inertia: 63.0e-6
    torque_limit: 17.0
    motor_torque_limit: 3.0
    damping: 0.01
    dry_friction: 0.2
  knee:
    gear_ratio: 9.33
    rotor_inertia: 63.0e-6
    torque_limit: 26.0
    motor_torque_limit: 3.0
    damping: 0.01
    dry_friction: 0.2

# (ab/ad, hip, knee) for every leg: the MIT home pose, where the author took the SRBM inertia.
nominal_joint_angles: [0.0, -1.45, 2.65]

# SRBM hip location of the front-left leg in the body frame; the other legs mirror it
# (x sign -1 for hind legs, y sign -1 for right legs).
srbm_hip_front_left: [0.19, 0.1, 0.0]

# Joint limits of the landing optimizer (tighter than the URDF's): ab/ad +-pi/3, hip +-pi/2,
# knee [0, 3 pi / 4].
optimizer_joint_limits:
  abad: [-1.0471975511965976, 1.0471975511965976]
  hip: [-1.5707963267948966, 1.5707963267948966]
  knee: [0.0, 2.356194490192345]
