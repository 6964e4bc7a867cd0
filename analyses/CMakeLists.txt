# The landkit CLI: one file per subcommand, registered in main.cc's explicit list (commands.h).
add_executable(landkit main.cc cli_common.cc)
target_link_libraries(landkit PRIVATE landkit_solvers landkit_plant landkit_report landkit_common CLI11::CLI11)
target_include_directories(landkit PRIVATE ${PROJECT_SOURCE_DIR})
# Versions recorded in run manifests, and the source dir used as fallback for default data.
target_compile_definitions(landkit PRIVATE
  LANDKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LANDKIT_IPOPT_VERSION="${IPOPT_VERSION}"
  LANDKIT_URDFDOM_VERSION="${urdfdom_VERSION}")
include(commands.cmake)
