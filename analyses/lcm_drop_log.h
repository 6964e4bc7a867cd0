// Writing a simulated drop as a Mini Cheetah LCM log (`landkit drop --lcm-log FILE`), so the
// hardware-log analyses (`landkit log ...`) run on simulated and real landings alike.
//
// TickRecorder wraps the drop's controller and keeps, per control tick, exactly what the
// controller was given (encoders and the body estimate it saw, after any state-estimate error
// the closed loop applies) and what it commanded. WriteDropLcmLog then writes one event per
// channel per tick (500 Hz with the default scenario), with the fields' robot meanings:
//   leg_control_data     q, qd: the encoders at the tick; p: foot position relative to the
//                        leg's ab/ad joint, body axes (forward kinematics of q); v = J(q) qd;
//                        tau_est: the joint torque the actuators applied over the physics step
//                        that ended at the tick (the robot estimates it from the motor
//                        currents; 0 at the first tick)
//   leg_control_command  tau_ff, q_des, qd_des, kp_joint, kd_joint of the tick's command;
//                        f_ff, p_des, v_des and the Cartesian gains 0 (joint-level control, as
//                        the landing controller and the PD baseline command the boards)
//   state_estimator      the estimate the controller saw: p, vWorld, vBody = R^T vWorld, rpy,
//                        omegaBody, omegaWorld = R omegaBody, quat (w, x, y, z) of R_WB. With the
//                        drop's state-estimate error (--estimate-error: bias and noise,
//                        --estimate-freeze: the release estimate until the first contact, as on
//                        the robot whose estimator was paused in the air) this is the perturbed
//                        estimate, so sensor noise and the hardware situation reach the log.
// Timestamps are the simulated tick times in microseconds (the first tick at 0).
#pragma once

#include <filesystem>
#include <vector>

#include "analyses/closed_loop.h"
#include "plant/controller_interface.h"
#include "plant/robot_model.h"
#include "toolkit/logs/mini_cheetah_log.h"

namespace landkit::analyses {

// A plant::Controller that forwards to `inner` and records every tick (input + command) into
// storage reserved up front for `max_ticks`; ticks beyond that are counted, not recorded.
// Tick() does not allocate.
class TickRecorder final : public plant::Controller {
 public:
  struct RecordedTick {
    plant::ControllerInput input;
    plant::JointCommand command;
  };
  TickRecorder(plant::Controller& inner, std::size_t max_ticks);
  void Reset(const plant::ControllerInput& first) override;
  plant::ControllerOutput Tick(const plant::ControllerInput& in) noexcept override;
  std::string_view Name() const noexcept override { return inner_.Name(); }
  const std::vector<RecordedTick>& ticks() const { return ticks_; }
  std::size_t dropped() const { return dropped_; }

 private:
  plant::Controller& inner_;
  std::vector<RecordedTick> ticks_;
  std::size_t dropped_ = 0;
};

// The three channels for the recorded ticks. `applied_torque[i]` is the torque applied over
// physics step i (RunRecord sample i, which ends at time t_{i+1}); `control_divider` physics
// steps per tick, so tick k happens at step k * control_divider.
logs::MiniCheetahLog MakeDropLcmLog(const plant::RobotModel& model,
                                    const std::vector<TickRecorder::RecordedTick>& ticks,
                                    const std::vector<plant::JointVector>& applied_torque,
                                    int control_divider);

// Throws common::ConfigError("--lcm-log", ...) if `path` cannot be created for writing (checked
// before a run so a typo does not cost the run); leaves an empty file.
void CheckLcmLogWritable(const std::filesystem::path& path);

// MakeDropLcmLog over a finished closed-loop run, written to `path` through lcm::LogFile.
// Returns the number of events written. Throws common::ConfigError on I/O errors or if the
// recorder dropped ticks (its capacity was too small for the run).
std::size_t WriteDropLcmLog(const std::filesystem::path& path, const plant::RobotModel& model,
                            const TickRecorder& recorder, const ClosedLoopResult& result,
                            int control_divider);

}  // namespace landkit::analyses
