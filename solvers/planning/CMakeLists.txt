# landkit_planning: the landing NLP (exact sparse derivatives), physical initial guess, plan
# checker, Ipopt adapter and the landing solve driver. Depends on plant + common.
# Ipopt is PRIVATE: its headers appear only in ipopt_solver.cc.
add_library(landkit_planning STATIC
  landing_nlp.cc
  landing_nlp_contact.cc
  landing_nlp_dynamics.cc
  landing_nlp_kinematics.cc
  landing_nlp_objective.cc
  landing_nlp_options.cc
  initial_guess.cc
  plan_checker.cc
  ipopt_solver.cc
  landing_solver.cc
  warmstart/plan_vector.cc
  warmstart/mlp.cc
  warmstart/network_warm_start.cc
)
target_link_libraries(landkit_planning PUBLIC landkit_plant landkit_common PRIVATE PkgConfig::IPOPT)
# Structured KKT solver (libpardiso.so, loaded by Ipopt for linear_solver "structured").
add_subdirectory(kkt)
target_link_libraries(landkit_planning PUBLIC landkit_kkt)
# landkit's own interior-point method (IpoptOptions::nlp_solver "ipm").
add_subdirectory(ipm)
