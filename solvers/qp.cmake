target_sources(landkit_solvers PRIVATE qp_solver.cc)
