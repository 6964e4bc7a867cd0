// The Mini Cheetah of data/robots/mini_cheetah (URDF + robot.yaml) and its SRBM parameters,
// loaded once per test process, for the tests that run on the real robot description (ODE world,
// landing solves, structured KKT solver on the landing NLP).
#pragma once

#include "plant/robot_loader.h"
#include "plant/robot_model.h"
#include "plant/srbm.h"
#include "plant/srbm_params.h"

namespace landkit::testing {

inline const plant::RobotModel& MiniCheetahModel() {
  static const plant::RobotModel model =
      plant::LoadRobotModel(LANDKIT_SOURCE_DIR "/data/robots/mini_cheetah");
  return model;
}

inline const plant::SrbmParams& MiniCheetahSrbm() {
  static const plant::SrbmParams srbm = plant::MakeSrbmParams(MiniCheetahModel());
  return srbm;
}

}  // namespace landkit::testing
