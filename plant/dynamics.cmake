target_sources(landkit_plant PRIVATE multibody.cc srbm_params.cc flight_swing.cc)
