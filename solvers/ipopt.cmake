# Ipopt adapter (the only file with Ipopt headers) and the landing solve driver.
target_sources(landkit_solvers PRIVATE ipopt_solver.cc landing_solver.cc)
