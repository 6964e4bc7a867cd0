# tests: multibody dynamics, SRBM parameters, MuJoCo cross-check
landkit_add_test(plant_multibody_test SOURCES multibody_test.cc LIBS landkit_plant LABELS unit)
landkit_add_test(plant_srbm_test SOURCES srbm_test.cc LIBS landkit_plant LABELS unit)
