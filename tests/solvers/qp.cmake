# tests: qp
find_package(ALGLIB REQUIRED)
landkit_add_test(qp_test
  SOURCES qp_test.cc
  LIBS landkit_solvers ${ALGLIB_LIB}
  LABELS unit)
target_include_directories(qp_test PRIVATE ${ALGLIB_INCLUDE_DIRS})
