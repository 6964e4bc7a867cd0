# tests of toolkit/sim (ODE world, outcome classification) and of the plant actuator model and
# baseline controllers the world is driven with.
landkit_add_test(actuator_model_test
  SOURCES actuator_model_test.cc
  LIBS landkit_plant
  LABELS unit)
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
