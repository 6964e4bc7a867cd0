# Landing NLP description (exact sparse derivatives), physical initial guess, plan checker.
target_sources(landkit_solvers PRIVATE
  landing_nlp.cc
  initial_guess.cc
  plan_checker.cc
)
