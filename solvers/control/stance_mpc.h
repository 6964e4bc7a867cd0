// Short-horizon convex MPC of the stance ground reaction forces over the single-rigid-body
// model: the formulation of the MIT Cheetah's convex MPC (forces as the only decisions, the
// trunk's rotation linearized about the measured attitude, friction pyramids as linear
// inequalities), solved every few ticks from the measured state. The landing controller uses
// it in stance and in the final phase to turn a reference trajectory (the plan placed in the
// world, or the stand target) into forces the feet can give: the plan's open-loop forces plus a
// PD feedback wrench split by a pseudo-inverse ask, after a large touchdown error, for pulling
// forces the QP below the WBC can only clip, and the trunk tips.
//
// Model (world frame W, point p = the trunk's reference point the WBC tracks, taken as the
// SRBM's centre of mass; mass m, inertia I_B about p; contact feet at r_i, fixed over the
// horizon at their measured positions):
//   ṗ = v,  v̇ = Σ f_i / m − g ẑ,
//   θ̇ = ω,  ω̇ = I_W⁻¹ (Σ (r_i − p_0) × f_i − ω_0 × I_W ω_0),   I_W = R_0 I_B R_0ᵀ,
// with θ the rotation vector of the attitude relative to the measured R_0 (θ_0 = 0; a
// reference attitude R_ref enters as θ_ref = Log(R_ref R_0ᵀ)). The state x = (θ, p, ω, v) ∈ R¹²
// is linear in the forces. With forces constant over a step of length dt the discretization
// is exact for this model: x_{k+1} = A x_k + B u_k + c with A = I + dt A_c (A_c² = 0),
// B = [dt²/2 I_W⁻¹[r]×; dt²/2 /m; dt I_W⁻¹[r]×; dt /m], c from gravity and the gyroscopic term.
// Steps may differ in length (a few short first steps, then long ones): each step uses its own
// dt_k in A, B and c, and its costs are weighted by dt_k / dt.
//
// Decisions: the forces of the contact feet, held over `blocks` blocks of steps (move blocking:
// block 0 is the first step, the others split the rest of the horizon evenly, the last takes
// the remainder), so the QP has 3 n_contact blocks variables. Cost
//   Σ_{k=1..N} w_k [(x_k − x_ref,k)ᵀ Q (x_k − x_ref,k) + α |u_k − f_ref,k|²],  w_k = dt_k / dt
// (Q diagonal: `weights`), condensed to ½ Uᵀ G U + gᵀ U and solved with the Goldfarb–Idnani
// solver of qp_solver.h under, per contact foot and block, fz_min ≤ f_z ≤ fz_max and
// |f_x|, |f_y| ≤ μ f_z. The answer is the first block's forces.
//
// Allocation: the constructor allocates everything; Solve does not allocate (one QP result per
// number of contact feet, sized in the constructor) and does not throw.
#pragma once

#include <array>

#include <Eigen/Core>

#include "plant/robot_model.h"
#include "solvers/control/qp_solver.h"
#include "solvers/control/wbc.h"

namespace landkit::solvers {

struct StanceMpcOptions {
  int horizon_steps = 10;  // N, in [1, kMaxSteps]
  double dt = 0.03;        // s per step, > 0
  // The first `first_steps` steps (in [0, N]) are `first_dt` long instead (s, > 0 when used):
  // a horizon that resolves the first tens of milliseconds (an impact) finely and still looks
  // far ahead. Each step's state and force costs are weighted by its length over dt, so the
  // cost stays a sum over time whatever the steps.
  int first_steps = 0;
  double first_dt = 0.01;
  int blocks = 3;          // force blocks, in [1, min(N, kMaxBlocks)]
  // Diagonal of Q: θ (rad), p (m), ω (rad/s), v (m/s), each per world axis x, y, z; >= 0.
  std::array<double, 12> weights{20.0, 20.0, 5.0, 10.0, 10.0, 50.0,
                                 1.0,  1.0,  0.5, 2.0,  2.0,  2.0};
  double force_weight = 1e-5;  // α, 1/N² (per step), > 0: keeps G positive definite
  double mu = 0.5;             // friction pyramid |f_x|, |f_y| <= mu f_z, > 0
  double fz_min = 0.0;         // N, >= 0
  double fz_max = 1000.0;      // N, > fz_min
  // Throws common::ConfigError naming the first invalid field.
  void Validate() const;
};

// The measured trunk state (W): attitude, point, world angular velocity, velocity.
struct StanceMpcState {
  Eigen::Matrix3d R_WB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();
};

enum class StanceMpcStatus {
  kOk,            // the QP's optimum; forces written
  kNoContact,     // no contact foot: nothing to decide (forces zeroed)
  kInvalidInput,  // non-finite state, reference or feet (forces zeroed)
  kQpFailed,      // the QP did not reach its optimum (forces zeroed); qp_status says why
};

class StanceMpc {
 public:
  static constexpr int kMaxSteps = 30;
  static constexpr int kMaxBlocks = 6;
  static constexpr int kStateSize = 12;

  // mass (kg), inertia about the reference point in the body frame, gravity (m/s², > 0).
  // Throws common::ConfigError for invalid options or parameters.
  StanceMpc(double mass, const Eigen::Matrix3d& inertia_B, double gravity,
            const StanceMpcOptions& options);

  // reference[k - 1] is the state wanted at the end of step k (k = 1..N, at StepEndTime(k - 1)
  // from now; its R_WB, p_W, omega_W, v_W),
  // f_ref[k - 1] the forces of step k the cost pulls towards (non-contact feet ignored).
  // Writes the first block's force of every contact foot (zero for the others) to *forces.
  // No allocation, no throw.
  StanceMpcStatus Solve(const StanceMpcState& x0,
                        const std::array<Eigen::Vector3d, plant::kNumLegs>& feet_W,
                        const StanceMask& contact, const StanceMpcState* reference,
                        const std::array<Eigen::Vector3d, plant::kNumLegs>* f_ref,
                        std::array<Eigen::Vector3d, plant::kNumLegs>* forces) noexcept;

  const StanceMpcOptions& options() const { return options_; }
  // Of the last Solve: the QP's status and active-set iterations, and the force of every
  // contact foot in every block (block b, foot i: forces_per_block(b)[i]).
  QpStatus qp_status() const { return qp_status_; }
  int qp_iterations() const { return qp_iterations_; }
  const std::array<Eigen::Vector3d, plant::kNumLegs>& BlockForces(int block) const {
    return block_forces_[block];
  }
  // First step of each block (block_start(blocks) = N).
  int BlockStart(int block) const { return block_start_[block]; }
  // The time from now at the end of step k (k in [0, N)).
  double StepEndTime(int k) const { return step_end_[k]; }
  const double* StepEndTimes() const { return step_end_.data(); }

 private:
  StanceMpcOptions options_;
  double mass_, gravity_;
  Eigen::Matrix3d inertia_B_;
  std::array<int, kMaxBlocks + 1> block_start_{};
  std::array<int, kMaxSteps> block_of_step_{};
  std::array<double, kMaxSteps> step_dt_{}, step_end_{};

  QpWorkspace workspace_;
  std::array<QpResult, plant::kNumLegs + 1> results_;  // by number of contact feet
  Eigen::MatrixXd gamma_, qgamma_, G_, A_in_, A_eq_;
  Eigen::VectorXd g_, b_in_, b_eq_;
  QpStatus qp_status_ = QpStatus::kInvalidInput;
  int qp_iterations_ = 0;
  std::array<std::array<Eigen::Vector3d, plant::kNumLegs>, kMaxBlocks> block_forces_{};
};

}  // namespace landkit::solvers
