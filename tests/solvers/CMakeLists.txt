# Tests of solvers/, one folder per library.
add_subdirectory(planning)
add_subdirectory(control)
