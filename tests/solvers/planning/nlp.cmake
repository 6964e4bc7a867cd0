# tests: nlp (landing NLP description, derivatives, guess, plan checker)
landkit_add_test(landing_nlp_test
  SOURCES landing_nlp_derivatives_test.cc landing_nlp_problem_test.cc landing_nlp_robot_test.cc
          landing_nlp_golden_test.cc
  LIBS landkit_solvers
  LABELS unit)
# Separate executable: it interposes malloc to count heap requests during evaluations.
landkit_add_test(landing_nlp_no_alloc_test
  SOURCES landing_nlp_no_alloc_test.cc
  LIBS landkit_solvers
  LABELS unit)
