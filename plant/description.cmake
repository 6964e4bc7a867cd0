target_sources(landkit_plant PRIVATE robot_loader.cc)
