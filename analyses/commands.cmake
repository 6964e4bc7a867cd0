# The sources of the `landkit` subcommands, one block per subcommand (see CMakeLists.txt for
# the three steps of adding one): target_sources(landkit_analyses PRIVATE <command>.cc) and
# the libraries the command needs.
target_sources(landkit_analyses PRIVATE model_command.cc)
target_sources(landkit_analyses PRIVATE solve_command.cc bench_solve_command.cc condition_sample.cc)
target_sources(landkit_analyses PRIVATE drop_command.cc drop_config.cc closed_loop.cc plan_latency.cc
                                        estimate_error.cc)
target_link_libraries(landkit_analyses PUBLIC landkit_sim)  # drop: the ODE world
target_sources(landkit_analyses PRIVATE euler_error_command.cc)
target_link_libraries(landkit_analyses PUBLIC landkit_integrate)
target_sources(landkit_analyses PRIVATE fit_box_command.cc foot_sweep_command.cc)
target_link_libraries(landkit_analyses PUBLIC landkit_fit)
target_sources(landkit_analyses PRIVATE box_validate_command.cc)
# envelope: sweeps of drops; the MPI executor only with -DLANDKIT_MPI=ON (else --mpi is an error)
target_sources(landkit_analyses PRIVATE envelope_command.cc envelope_spec.cc envelope_run.cc
                                        envelope_mpi.cc worker_processes.cc)
if(LANDKIT_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)  # the C API, compiled as C++
  target_link_libraries(landkit_analyses PUBLIC MPI::MPI_CXX)
  target_compile_definitions(landkit_analyses PRIVATE LANDKIT_HAVE_MPI=1 OMPI_SKIP_MPICXX=1
                                                      MPICH_SKIP_MPICXX=1)
endif()
# log: Mini Cheetah LCM logs (export, analyze, foot-angles) and drop --lcm-log
target_sources(landkit_analyses PRIVATE log_command.cc log_analysis.cc lcm_drop_log.cc)
target_link_libraries(landkit_analyses PUBLIC landkit_logs)
# dataset: seeded solves -> the learned warm start's training data (toolkit/learn), on the
# envelope's worker processes
target_sources(landkit_analyses PRIVATE dataset_command.cc)
target_link_libraries(landkit_analyses PUBLIC landkit_learn)
# train-warmstart: the warm-start network; LibTorch only in the plugin it loads on demand
# (toolkit/learn/train_plugin.h), built with the binary.
target_sources(landkit_analyses PRIVATE train_warmstart_command.cc)
target_link_libraries(landkit_analyses PUBLIC landkit_learn_train)
target_compile_definitions(landkit_analyses PRIVATE
  LANDKIT_TORCH_PLUGIN="$<TARGET_FILE:landkit_torch_train>")
add_dependencies(landkit_analyses landkit_torch_train)
