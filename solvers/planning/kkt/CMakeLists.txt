# landkit_kkt: the structured KKT solver, built as a shared library with soname libpardiso.so
# so that Ipopt's run-time loader (`linear_solver pardiso`) picks it up. Linked into every
# landkit binary through landkit_solvers, which makes it a load-time dependency (build-tree
# RUNPATH): Ipopt's dlopen("libpardiso.so") then returns this already-loaded library.
find_library(LANDKIT_LAPACK_LIB NAMES lapack REQUIRED)
find_library(LANDKIT_DMUMPS_SEQ_LIB NAMES dmumps_seq REQUIRED)
find_path(LANDKIT_DMUMPS_INCLUDE dmumps_c.h REQUIRED)
add_library(landkit_kkt SHARED
  block_tridiagonal_ldlt.cc
  structured_kkt.cc
  mumps_fallback.cc
  structured_solver.cc
)
set_target_properties(landkit_kkt PROPERTIES OUTPUT_NAME pardiso)  # libpardiso.so, no version
target_include_directories(landkit_kkt PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${LANDKIT_DMUMPS_INCLUDE})
target_link_libraries(landkit_kkt PRIVATE Eigen3::Eigen ${LANDKIT_LAPACK_LIB} ${LANDKIT_DMUMPS_SEQ_LIB})
