# tests: real-time landing controller and plan worker (scripted plan sources, no Ipopt)
landkit_add_test(landing_controller_test
  SOURCES landing_controller_test.cc
  LIBS landkit_solvers landkit_plant
  LABELS unit)
# Separate executable: it interposes malloc to count heap requests during Tick().
landkit_add_test(landing_controller_no_alloc_test
  SOURCES landing_controller_no_alloc_test.cc
  LIBS landkit_solvers landkit_plant
  LABELS unit)
# Real Ipopt plans in an ODE drop (minimal closed loop; the full harness is `landkit drop`).
landkit_add_test(landing_controller_drop_test
  SOURCES landing_controller_drop_test.cc
  LIBS landkit_solvers landkit_sim landkit_plant
  LABELS integration)
# Real Ipopt re-plans: warm start from the previous plan with its multipliers, cold fallback label.
landkit_add_test(plan_source_test
  SOURCES plan_source_test.cc
  LIBS landkit_solvers landkit_plant
  LABELS integration)
