# Actuator torque-speed model and the baseline controllers (PD hold, zero torque) implementing
# the controller interface of controller_interface.h.
target_sources(landkit_plant PRIVATE actuator_model.cc pd_controller.cc)
