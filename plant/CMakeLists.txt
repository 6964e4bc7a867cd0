# landkit_plant: robot description, kinematics, SRBM, full multibody dynamics.
# Depends on landkit_common only. Each part lists its own sources explicitly in its .cmake file.
add_library(landkit_plant STATIC)
target_link_libraries(landkit_plant PUBLIC landkit_common Eigen3::Eigen PRIVATE urdfdom::urdfdom_model)
include(description.cmake)  # URDF/YAML loading, kinematics
include(dynamics.cmake)     # multibody dynamics, SRBM parameters
include(actuation.cmake)   # actuator torque-speed model, PD-hold / zero-torque controllers
