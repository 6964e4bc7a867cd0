# Real-time landing controller (airborne PD, plan requests, touchdown, WBC tracking, fallback)
# and its plan worker (latency model, one solver thread).
find_package(Threads REQUIRED)
target_sources(landkit_solvers PRIVATE landing_controller.cc plan_worker.cc)
target_link_libraries(landkit_solvers PUBLIC Threads::Threads)
