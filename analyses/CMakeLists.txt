# The landkit CLI: one file per subcommand, registered in main.cc's explicit list.
add_executable(landkit main.cc)
target_link_libraries(landkit PRIVATE landkit_solvers landkit_plant landkit_report landkit_common CLI11::CLI11)
include(commands.cmake)
