# landkit_solvers: landing NLP, Ipopt adapter, QP, WBC, controller. Depends on plant + common.
# Ipopt is PRIVATE: its headers appear only in ipopt_solver.cc.
add_library(landkit_solvers STATIC)
target_link_libraries(landkit_solvers PUBLIC landkit_plant landkit_common PRIVATE PkgConfig::IPOPT)
# Structured KKT solver (libpardiso.so, loaded by Ipopt for linear_solver "structured").
add_subdirectory(kkt)
target_link_libraries(landkit_solvers PUBLIC landkit_kkt)
include(nlp.cmake)    # landing NLP description, initial guess, solution checker
include(ipopt.cmake)  # Ipopt adapter
include(qp.cmake)     # dense QP solver
include(wbc.cmake)    # whole-body controller (WBIC)
include(controller.cmake OPTIONAL)  # real-time landing controller + plan worker
