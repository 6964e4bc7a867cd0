# target_sources(landkit PRIVATE <command>.cc) — one line per subcommand
target_sources(landkit PRIVATE model_command.cc)
target_sources(landkit PRIVATE solve_command.cc bench_solve_command.cc)
target_sources(landkit PRIVATE drop_command.cc drop_config.cc closed_loop.cc plan_latency.cc)
target_link_libraries(landkit PRIVATE landkit_sim)  # drop: the ODE world
target_sources(landkit PRIVATE euler_error_command.cc)
target_link_libraries(landkit PRIVATE landkit_integrate)
target_sources(landkit PRIVATE fit_box_command.cc foot_sweep_command.cc)
target_link_libraries(landkit PRIVATE landkit_fit)
target_sources(landkit PRIVATE box_validate_command.cc)
