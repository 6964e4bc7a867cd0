# analyses/: the `landkit` CLI on top of every library of the project.
#
# landkit_analyses is a library holding every subcommand and the closed-loop harness
# (closed_loop, drop_config); `landkit` is main.cc linked against it, and the tests and
# benchmarks link the same library instead of compiling analyses sources themselves.
# Adding a subcommand (three lines, no static self-registration):
#   1. commands.cmake: `target_sources(landkit_analyses PRIVATE <name>_command.cc)` (plus the
#      libraries it needs with target_link_libraries(landkit_analyses PUBLIC ...));
#   2. commands.h: declare `void Register<Name>Command(CLI::App&, CliSession&);`
#   3. main.cc: call it in the list (that order is the order of `landkit --help`).
add_library(landkit_analyses STATIC cli_common.cc)
target_link_libraries(landkit_analyses PUBLIC landkit_solvers landkit_plant landkit_report
                      landkit_common CLI11::CLI11)
target_include_directories(landkit_analyses PUBLIC ${PROJECT_SOURCE_DIR})
# Versions recorded in run manifests, and the source dir used as fallback for default data.
target_compile_definitions(landkit_analyses PRIVATE
  LANDKIT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  LANDKIT_IPOPT_VERSION="${IPOPT_VERSION}"
  LANDKIT_URDFDOM_VERSION="${urdfdom_VERSION}")
include(commands.cmake)

add_executable(landkit main.cc)
target_link_libraries(landkit PRIVATE landkit_analyses)
