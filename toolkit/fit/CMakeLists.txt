# landkit_fit: Ceres fitting problems (kinematic-box calibration). Ceres stays private: its
# headers appear only in this folder's .cc files. May use plant and common (the layering of the
# top-level README);
# box_fit needs only common.
find_package(Ceres REQUIRED)
add_library(landkit_fit STATIC
  box_fit.cc
)
target_link_libraries(landkit_fit
  PUBLIC landkit_common
  PRIVATE Ceres::ceres)
