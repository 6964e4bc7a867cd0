# Tests of landkit_planning: NLP, Ipopt adapter, landing solver, structured KKT solver.
include(nlp.cmake)
include(ipopt.cmake)
include(kkt.cmake)
include(warmstart.cmake)
# tests: landkit's interior-point solver (small NLPs with known optima; the landing NLP)
landkit_add_test(ipm_solver_test SOURCES ipm/interior_point_solver_test.cc
  LIBS landkit_solvers LABELS unit)
landkit_add_test(ipm_landing_test SOURCES ipm/ipm_landing_test.cc
  LIBS landkit_solvers landkit_plant LABELS integration)
# tests: the learned warm start's vectors (heading-frame input, flattened plan, metadata check)
landkit_add_test(plan_vector_test SOURCES plan_vector_test.cc
  LIBS landkit_solvers landkit_plant LABELS unit)
