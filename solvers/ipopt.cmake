target_sources(landkit_solvers PRIVATE ipopt_solver.cc)
