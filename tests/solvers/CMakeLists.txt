include(nlp.cmake)
include(ipopt.cmake)
include(qp.cmake)
include(wbc.cmake)
