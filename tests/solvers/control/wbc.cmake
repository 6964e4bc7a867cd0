# tests: whole-body controller
landkit_add_test(wbc_test
  SOURCES wbc_test.cc
  LIBS landkit_solvers
  LABELS unit)
# Separate executable: it interposes malloc to count heap requests during Compute().
landkit_add_test(wbc_no_alloc_test
  SOURCES wbc_no_alloc_test.cc
  LIBS landkit_solvers
  LABELS unit)
# Compute against a plain SVD-based task-priority reference kept in the test.
landkit_add_test(wbc_reference_test
  SOURCES wbc_reference_test.cc
  LIBS landkit_solvers
  LABELS unit)
# Stance-force MPC: optimality against a step-by-step simulation of its model, bounds, no
# allocation (this executable interposes malloc).
landkit_add_test(stance_mpc_test
  SOURCES stance_mpc_test.cc
  LIBS landkit_solvers
  LABELS unit)
