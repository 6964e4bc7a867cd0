# tests of toolkit/sim: ODE world, outcome classification, drops under the baseline controller.
landkit_add_test(outcome_test
  SOURCES outcome_test.cc
  LIBS landkit_sim
  LABELS unit)
landkit_add_test(ode_world_test
  SOURCES ode_world_test.cc
  LIBS landkit_sim
  LABELS unit)
landkit_add_test(ode_drop_test
  SOURCES ode_drop_test.cc
  LIBS landkit_sim
  LABELS integration)
