# solvers/: the two halves of the landing stack, one library each.
#   planning/  landkit_planning: landing NLP, initial guess, plan checker, Ipopt adapter, landing
#              solve driver, and the structured KKT solver Ipopt loads (planning/kkt).
#   control/   landkit_control: dense QP, whole-body controller, real-time landing controller and
#              its plan worker. Depends on landkit_planning (the controller requests plans).
# landkit_solvers is the umbrella that links both, for analyses, tests and benchmarks.
add_subdirectory(planning)
add_subdirectory(control)
add_library(landkit_solvers INTERFACE)
target_link_libraries(landkit_solvers INTERFACE landkit_planning landkit_control)
