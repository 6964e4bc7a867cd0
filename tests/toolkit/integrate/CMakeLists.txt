# tests of toolkit/integrate: closed-form problems, failure statuses, fixed-step orders, SRBM.
# The SRBM test uses only the header-only plant/srbm.h, so it does not link landkit_plant.
landkit_add_test(integrate_test
  SOURCES integrator_test.cc srbm_integration_test.cc
  LIBS landkit_integrate
  LABELS unit)
landkit_add_test(plan_rollout_test
  SOURCES plan_rollout_test.cc
  LIBS landkit_integrate landkit_plant
  LABELS unit)
