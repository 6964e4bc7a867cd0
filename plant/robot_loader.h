// Loads the const RobotModel (robot_model.h) from a URDF (links, joints, inertias, limits,
// collision geometry; parsed with urdfdom) plus a YAML file for what URDF cannot hold (gear
// ratios, rotor inertias, motor constants, torque clamps, friction, nominal pose, optimizer
// limits). The files of the default robot are data/robots/mini_cheetah/{mini_cheetah.urdf,
// robot.yaml}; their provenance is in the README.md beside them.
//
// Guarantees: the returned model is complete and validated, or a common::ConfigError is thrown
// whose one-line message names the file and the link / joint / key at fault and what was
// expected. Checks: exactly the 13 links trunk, <leg>_abad, <leg>_thigh, <leg>_shank and the 12
// revolute joints <leg>_{abad,hip,knee}_joint (leg order FR, FL, HR, HL) in a tree rooted at the
// trunk; positive finite masses; finite, symmetric, positive-definite inertias that satisfy the
// triangle inequality of their principal moments; unit joint axes (ab/ad +x, hip and knee -y,
// the convention of leg_kinematics.h); ordered, finite limits identical across the four legs;
// URDF effort limits equal to the YAML torque clamps; the leg structure the analytic IK assumes
// (hip offset along y only; thigh and shank along -z with no x offset; joint frames not rotated);
// named collision elements trunk_box (box), <leg>_knee (sphere on the thigh at the knee joint)
// and <leg>_foot (sphere on the shank; its centre is the foot point). No other links or joints.
//
// urdfdom may print its own diagnostics to the console when a file does not parse; the
// ConfigError is the authoritative message. Setup-time only: allocates, reads files.
#pragma once

#include <string>

#include "plant/robot_model.h"

namespace landkit::plant {

inline constexpr const char* kRobotUrdfFile = "mini_cheetah.urdf";
inline constexpr const char* kRobotYamlFile = "robot.yaml";

// Reads <robot_dir>/mini_cheetah.urdf and <robot_dir>/robot.yaml.
RobotModel LoadRobotModel(const std::string& robot_dir);
RobotModel LoadRobotModel(const std::string& urdf_path, const std::string& yaml_path);

// Checks a rigid-body inertia (kg m^2, about the COM): finite, symmetric to 1e-12 relative,
// positive definite, principal moments satisfying a + b >= c (with a 1e-12 relative
// tolerance). Returns an empty string when valid, else what is wrong (for messages and tests).
std::string InertiaProblem(const Eigen::Matrix3d& inertia);

}  // namespace landkit::plant
