# tests: multibody dynamics, SRBM parameters, MuJoCo cross-check
landkit_add_test(plant_multibody_test SOURCES multibody_test.cc LIBS landkit_plant LABELS unit)
landkit_add_test(plant_srbm_test SOURCES srbm_test.cc LIBS landkit_plant LABELS unit)
# Debian's mujoco CMake config lists /usr/include/libqhull_r (absent without libqhull-dev) in
# its imported target, which makes CMake's generate step fail: link the library directly.
find_library(LANDKIT_MUJOCO_LIB mujoco REQUIRED)
find_path(LANDKIT_MUJOCO_INCLUDE mujoco/mujoco.h REQUIRED)
landkit_add_test(plant_mujoco_crosscheck_test SOURCES mujoco_crosscheck_test.cc
                 LIBS landkit_plant ${LANDKIT_MUJOCO_LIB} LABELS unit)
target_include_directories(plant_mujoco_crosscheck_test PRIVATE ${LANDKIT_MUJOCO_INCLUDE})
# Separate executable: it interposes malloc to count heap requests during the algorithms.
landkit_add_test(plant_multibody_no_alloc_test
                 SOURCES multibody_no_alloc_test.cc LIBS landkit_plant LABELS unit)
landkit_add_test(actuator_model_test SOURCES actuator_model_test.cc LIBS landkit_plant LABELS unit)
landkit_add_test(plant_flight_swing_test SOURCES flight_swing_test.cc LIBS landkit_plant LABELS unit)
