# target_sources(landkit PRIVATE <command>.cc) — one line per subcommand
target_sources(landkit PRIVATE model_command.cc)
target_sources(landkit PRIVATE solve_command.cc bench_solve_command.cc)
