# landkit_sim: the simulation World interface, the ODE implementation (OdeWorld) and the
# classification of recorded drops. Depends on landkit_plant. ODE is PRIVATE: its headers
# appear only in ode_world.cc.
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
add_library(landkit_sim STATIC
  ode_world.cc
  outcome.cc
)
target_link_libraries(landkit_sim PUBLIC landkit_plant landkit_common PRIVATE PkgConfig::ODE)
