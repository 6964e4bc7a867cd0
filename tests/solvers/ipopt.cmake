# tests: Ipopt adapter (textbook NLPs) and the landing solve driver
landkit_add_test(ipopt_solver_test SOURCES ipopt_solver_test.cc
  LIBS landkit_solvers LABELS unit)
