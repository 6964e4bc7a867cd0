# landkit_integrate: SUNDIALS integrators (CVODE, ARKODE ERKStep) and fixed-step explicit
# methods over any right-hand side f(t, x). SUNDIALS stays private: its headers appear only in
# integrator.cc. May use plant (the layering of the top-level README); the library itself
# needs only common.
find_package(SUNDIALS REQUIRED COMPONENTS cvode arkode nvecserial sunmatrixdense sunlinsoldense
             sunnonlinsolfixedpoint)
add_library(landkit_integrate STATIC
  integrator.cc
  plan_rollout.cc
)
target_link_libraries(landkit_integrate
  PUBLIC landkit_common Eigen3::Eigen
  PRIVATE SUNDIALS::cvode SUNDIALS::arkode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense
          SUNDIALS::sunlinsoldense SUNDIALS::sunnonlinsolfixedpoint)
# plan_rollout.cc integrates the SRBM and the multibody plant under a plan's inputs.
target_link_libraries(landkit_integrate PUBLIC landkit_plant)
