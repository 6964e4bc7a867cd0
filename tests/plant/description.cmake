# tests: robot description (URDF + YAML loader), leg kinematics, the strict YAML reader.
landkit_add_test(robot_description_test
  SOURCES robot_loader_test.cc leg_kinematics_test.cc
  LIBS landkit_plant urdfdom::urdfdom_model
  LABELS unit)
# The strict YAML reader lives in toolkit/common; its test is registered here (by its owner)
# so tests/toolkit/common/CMakeLists.txt stays with the CSV/manifest tests.
landkit_add_test(yaml_config_test
  SOURCES ${PROJECT_SOURCE_DIR}/tests/toolkit/common/yaml_config_test.cc
  LIBS landkit_common
  LABELS unit)
