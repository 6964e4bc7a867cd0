// Post-analysis of a landing recorded in a Mini Cheetah LCM log (toolkit/logs), on hardware or
// from `landkit drop --lcm-log`. Everything is computed from the three logged channels and the
// robot model's leg kinematics and torque limits; nothing from the simulator.
//
// Time base: the leg_control_data events (t = s since the log's first decoded event). The
// estimator channel is sampled at each of those times with its latest event at or before it,
// the command channel with its latest event strictly before it (the command in effect while
// the sample was measured; each tick's command is logged with the data it was computed from).
// Before a channel's first event its values are NaN (commands: qd_des = 0).
//
// Touchdown, per leg, two ways:
//   encoder  the first sample (after arm_time) at which a joint's velocity error
//            |qd - qd_des| exceeds qd_threshold — the landing controller's own detector; then
//            moved back to the first sample of the jump: the sample after the last one whose
//            joint acceleration |dqd/dt| (from the previous sample) was below accel_threshold
//            (the impact is where the rates start to jump; the velocity threshold may be
//            crossed a sample or two later). Without a command channel, qd_des = 0.
//   torque   the first sample at which the vertical (world) foot force estimated from tau_est
//            pushes up with more than force_threshold. (In flight the leg's own inertia makes
//            the estimate pull down by up to ~45 N when a joint target stops: |f| would fire.)
// The landing's touchdown is the earliest leg's encoder touchdown (the torque one if no leg
// has an encoder touchdown).
//
// Ground reaction forces from tau_est: with the leg's own inertia neglected (the Mini Cheetah's
// legs weigh ~10 % of the robot), tau = J(q)^T f_foot on the leg, so the force the ground
// exerts on the foot is f_B = -J^-T tau_est in body axes, f_W = R_WB f_B with the estimator's
// attitude. Legs at a singular configuration (|det J| < 1e-6 m^3) give NaN.
//
// Falling condition at touchdown: the estimator's p, rpy, v_W, omega_B at the last sample
// before the touchdown sample (the impact changes the velocities within one sample); the height of the body above the touching feet (kinematic: -z of R_WB p_B_foot,
// independent of the estimator's height); estimate_frozen if the estimator output did not
// change at all from the log start to touchdown (the robot's estimator paused in the air): the
// estimated falling condition is then not the real one.
//
// Through the landing: body height above the stance feet (mean over the legs that touched),
// estimated height and attitude, min height / max tilt after touchdown; peak |tau_est| per
// joint vs the model's torque limit and the time spent at >= saturation_fraction of it;
// settle time = start of the trailing interval, at least settle_hold long, in which
// |v_W| < settle_speed and |omega_B| < settle_rate (NaN if none); final heights = means over the
// last final_window.
//
// With a plan (a knots.csv of `landkit solve`): the plan's first contact knot is aligned with
// the log's touchdown, its yaw and horizontal position with the estimate's at touchdown; at
// each plan knot inside the log the desired body height (ground-relative in the plan) is
// compared with the height above the feet, the desired velocity, attitude and forces with the
// estimated ones: RMS and max errors.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "plant/controller_interface.h"
#include "plant/robot_model.h"
#include "solvers/planning/landing_nlp.h"
#include "toolkit/logs/mini_cheetah_log.h"

namespace landkit::analyses {

struct LogAnalysisOptions {
  double qd_threshold = 4.0;        // rad/s on |qd - qd_des| (the landing controller's default)
  double accel_threshold = 400.0;   // rad/s^2, the refinement of the encoder touchdown
  double arm_time = 0.02;           // s after the first sample before touchdowns are detected
  double force_threshold = 30.0;    // N, upward f_z of the tau_est force estimate
  double saturation_fraction = 0.99;
  double settle_speed = 0.1;        // m/s
  double settle_rate = 0.5;         // rad/s
  double settle_hold = 0.2;         // s
  double final_window = 0.1;        // s
  double plan_contact_force = 5.0;  // N, a plan knot with f_z above this is in contact
  void Validate() const;            // throws common::ConfigError naming the field
};

// Per leg_control_data sample.
struct LogSeries {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p_W, rpy, v_W, omega_B;           // estimator (NaN if none)
  std::vector<std::array<Eigen::Vector3d, plant::kNumLegs>> grf_W;  // from tau_est, N
  std::vector<std::array<Eigen::Vector3d, plant::kNumLegs>> foot_W;  // foot - B origin, world axes
  std::vector<plant::JointVector> tau_est, qd_error;
  std::vector<double> height_above_feet;  // NaN before the first touchdown
  std::size_t size() const { return t.size(); }
};

struct FallingCondition {
  double t = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d p_W = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d rpy = p_W, v_W = p_W, v_B = p_W, omega_B = p_W;
  double height_above_feet = std::numeric_limits<double>::quiet_NaN();
  bool estimate_frozen = false;
};

struct JointTorqueStats {
  double peak = 0.0;            // max |tau_est|, N m
  double limit = 0.0;           // the model's torque limit, N m
  double time_saturated = 0.0;  // s at >= saturation_fraction * limit
};

struct PlanTracking {
  bool available = false;
  int knots_compared = 0;
  double t_plan_touchdown = 0.0;  // s, plan time of its first contact knot
  double rms_height = 0.0, max_height = 0.0;          // m
  double rms_velocity = 0.0, max_velocity = 0.0;      // m/s, |v_des - v|
  double rms_attitude = 0.0, max_attitude = 0.0;      // rad, max(|d roll|, |d pitch|)
  double rms_force_z = 0.0, max_force_z = 0.0;        // N, summed f_z
  double rms_force = 0.0;                             // N, per-leg |f_des - f| (legs in contact)
  // One row per compared knot: t (log time), z_des, z, vx_des, vx, vy_des, vy, vz_des, vz,
  // roll_des, roll, pitch_des, pitch, fz_des, fz.
  std::vector<std::array<double, 15>> rows;
};

struct LandingAnalysis {
  LogSeries series;
  std::array<double, plant::kNumLegs> touchdown_encoder{};  // s, NaN if not detected
  std::array<double, plant::kNumLegs> touchdown_torque{};
  double touchdown = std::numeric_limits<double>::quiet_NaN();
  int first_leg = -1;
  bool has_commands = false;
  FallingCondition fall;
  std::array<JointTorqueStats, plant::kNumJoints> joints{};
  std::array<double, plant::kNumLegs> peak_grf{};  // max |f_W|, N
  double peak_total_grf_z = 0.0;                   // N
  double min_height_above_feet = std::numeric_limits<double>::quiet_NaN();
  double min_estimated_height = std::numeric_limits<double>::quiet_NaN();
  double max_tilt = std::numeric_limits<double>::quiet_NaN();  // rad after touchdown
  double settle_time = std::numeric_limits<double>::quiet_NaN();
  double final_height_above_feet = std::numeric_limits<double>::quiet_NaN();
  double final_estimated_height = std::numeric_limits<double>::quiet_NaN();
  Eigen::Vector3d final_rpy = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  double duration = 0.0;
  PlanTracking plan;
};

// Throws common::ConfigError if the log has no leg_control_data event (nothing to analyse).
LandingAnalysis AnalyzeLanding(const plant::RobotModel& model, const logs::MiniCheetahLog& log,
                               const LogAnalysisOptions& options,
                               const solvers::LandingPlan* plan = nullptr);

// One row per leg with a touchdown: the foot placement relative to its SRBM hip at touchdown
// (world axes, the frame of the kinematic box) and the body velocity then, in the columns of
// the foot table `landkit fit-box` reads (toolkit/fit/box_fit.h).
struct FootAngleRow {
  int leg = 0;
  Eigen::Vector3d rpy, v_B, p_rel;
  double touchdown_t = 0.0;
};
std::vector<FootAngleRow> FootAngleRows(const plant::RobotModel& model,
                                        const logs::MiniCheetahLog& log,
                                        const LandingAnalysis& analysis);

}  // namespace landkit::analyses
