# tests: robot description (URDF + YAML loader), leg kinematics.
landkit_add_test(robot_description_test
  SOURCES robot_loader_test.cc leg_kinematics_test.cc
  LIBS landkit_plant urdfdom::urdfdom_model
  LABELS unit)
