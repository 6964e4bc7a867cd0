# landkit's primal-dual interior-point solver (interior_point_solver.h). Part of
# landkit_planning (it uses the SparseNlp interface, the result / warm-start types of
# ipopt_solver.h and the structured KKT factorization of kkt/); no Ipopt headers.
target_sources(landkit_planning PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/interior_point_solver.cc)
