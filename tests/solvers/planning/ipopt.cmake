# tests: Ipopt adapter (textbook NLPs) and the landing solve driver (real landing solves)
landkit_add_test(ipopt_solver_test SOURCES ipopt_solver_test.cc
  LIBS landkit_solvers LABELS unit)
landkit_add_test(landing_solver_test SOURCES landing_solver_test.cc
  LIBS landkit_solvers landkit_plant LABELS integration)
