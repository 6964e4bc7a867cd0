# landkit_control: dense QP solver, whole-body controller (task priority in the contact null
# space + WBIC QP) on the multibody plant, the real-time landing controller (airborne PD, plan
# requests, touchdown, WBC tracking, faults) and its plan worker (one solver thread).
find_package(Threads REQUIRED)
add_library(landkit_control STATIC
  qp_solver.cc
  wbc.cc
  stance_mpc.cc
  landing_controller.cc
  plan_worker.cc
)
target_link_libraries(landkit_control PUBLIC landkit_planning landkit_plant landkit_common
  Threads::Threads)
