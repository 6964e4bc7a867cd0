# tests: structured KKT solver (dense references on random systems, the PARDISO entry points)
# and on the real landing NLP (matrices of real solves, plans against the MUMPS reference).
landkit_add_test(kkt_structured_test SOURCES kkt/kkt_structured_test.cc
  LIBS landkit_kkt Eigen3::Eigen LABELS unit)
landkit_add_test(kkt_landing_test SOURCES kkt/kkt_landing_test.cc
  LIBS landkit_solvers landkit_plant LABELS integration)
