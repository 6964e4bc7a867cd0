# target_sources(landkit PRIVATE <command>.cc) — one line per subcommand
