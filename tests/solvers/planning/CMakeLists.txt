# Tests of landkit_planning: NLP, Ipopt adapter, landing solver, structured KKT solver.
include(nlp.cmake)
include(ipopt.cmake)
include(kkt.cmake)
