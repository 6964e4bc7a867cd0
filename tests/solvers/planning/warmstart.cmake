# tests: the learned warm start's network without LibTorch (solvers/planning/warmstart/mlp.h),
# against files from the writer of toolkit/learn/mlp_export.h.
landkit_add_test(mlp_test
  SOURCES warmstart/mlp_test.cc
  LIBS landkit_planning landkit_learn_train
  LABELS unit)
# Separate executable: it interposes malloc to count heap requests during Predict.
landkit_add_test(mlp_no_alloc_test
  SOURCES warmstart/mlp_no_alloc_test.cc
  LIBS landkit_planning landkit_learn_train
  LABELS unit)
# The network's prediction as the solver's and the controller's start (real Ipopt solves).
landkit_add_test(network_warm_start_test
  SOURCES warmstart/network_warm_start_test.cc
  LIBS landkit_solvers landkit_plant landkit_learn_train
  LABELS integration)
