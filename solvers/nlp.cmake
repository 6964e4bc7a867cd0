target_sources(landkit_solvers PRIVATE landing_nlp.cc)
