# tests: robot description, kinematics
