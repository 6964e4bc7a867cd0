// `landkit model [--robot DIR]`: what the robot description gives — masses, the SRBM mass and
// composite inertia at the nominal pose, hip locations, joint and torque limits, gear ratios and
// reflected rotor inertias. Prints a summary on stdout; with --out also writes model.json,
// bodies.csv and manifest.json there.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "analyses/cli_common.h"
#include "plant/robot_model.h"
#include "plant/srbm.h"

namespace landkit::analyses {

struct ModelCommandOptions {
  CommonOptions common;
  std::string robot_dir;  // empty: data/robots/mini_cheetah (cwd, else the source tree)
};

// The model and its SRBM as one JSON document (full double precision, SI units, body frame B).
nlohmann::json ModelToJson(const plant::RobotModel& model, const plant::SrbmParams& srbm,
                           const Eigen::Vector3d& srbm_com_offset_B);

// Runs the command; returns the exit code. Throws common::ConfigError on bad input.
int RunModelCommand(const ModelCommandOptions& options, const CliSession& session);

}  // namespace landkit::analyses
