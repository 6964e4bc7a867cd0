# Tests of landkit_control: QP, WBC, landing controller and plan worker.
include(qp.cmake)
include(wbc.cmake)
include(controller.cmake)
