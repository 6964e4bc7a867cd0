# tests: nlp (landing NLP description, derivatives, guess, plan checker)
landkit_add_test(landing_nlp_test
  SOURCES landing_nlp_derivatives_test.cc landing_nlp_problem_test.cc
  LIBS landkit_solvers
  LABELS unit)
