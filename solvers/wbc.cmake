# Whole-body controller (task priority in the contact null space + WBIC QP) on the multibody plant.
target_sources(landkit_solvers PRIVATE wbc.cc)
