// The learned warm start: a network (Mlp, mlp.h) that maps the falling condition to a whole
// landing plan, turned into a LandingWarmStart for LandingSolver.
//
// The network predicts the plan in the heading frame from z = NetworkInput(condition)
// (plan_vector.h); Predict rotates it back to the world frame, the frame LandingWarmStart
// expects. The raw prediction is used as it is: making it contact-consistent first (no force
// before each leg's predicted touchdown, stance feet on the ground and held, IK joint angles)
// was measured worse (bench-solve on 30 held-out conditions with ipm: 43 % converged in 77
// iterations against 100 % in 26 from the raw prediction): moving forces and feet breaks the
// rotational dynamics by far more (defect ~5 rad/s) than the complementarity rows it repairs.
// The prediction is a primal point only: LandingSolver clips it into the NLP's
// variable bounds (LandingWarmStart::clip_to_bounds; a regression lies slightly outside
// bounds that are active at the optimum, e.g. zero forces in flight) and the NLP solver
// initializes the multipliers as for a cold start (Ipopt: bound multipliers 1, constraint
// multipliers by least squares; landkit's ipm the same), with the barrier parameter of the
// IpoptOptions in use (mu_init). A network carries the plan-vector metadata of the dataset it
// was trained on: loading it for NLP options of another grid is refused (CheckPlanVectorGrid);
// for another formulation (e.g. the controller's own knee bound) the prediction is still a
// start, and FormulationDifferences() names what differs so that the caller can say so.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "solvers/planning/landing_solver.h"
#include "solvers/planning/warmstart/mlp.h"

namespace landkit::solvers {

class NetworkWarmStart {
 public:
  // Loads the weights file and checks its grid against `options` (CheckPlanVectorGrid; needs
  // options.heading_frame). Throws common::ConfigError naming the file.
  NetworkWarmStart(const std::string& path, const LandingNlpOptions& options);

  // The predicted plan for a condition, in the world frame (t from the grid, tau zero).
  // Allocates; thread-compatible (one instance per thread).
  LandingPlan Predict(const FallCondition& world) const;
  // Whether the condition (in the heading frame) lies inside the ranges the training data were
  // drawn from (meta "generation.ranges" of `landkit dataset`: |roll|, |pitch|, |omega_i|,
  // |v_x|, |v_y| and v_z), widened by kRangeMargin of each range; true for every condition if
  // the file does not say. Outside them the prediction is an extrapolation (measured: from a
  // release at rest, v = 0 against the trained v_z in [-6, -2] m/s, the network start failed
  // after 22 iterations where the cold start converged).
  bool Covers(const FallCondition& world) const;
  static constexpr double kRangeMargin = 0.1;

  // Predict() as a primal warm start (no multipliers, clip_to_bounds set).
  LandingWarmStart MakeWarmStart(const FallCondition& world) const;

  // How MakeWarmStart initializes the multipliers: not at all (the default: the NLP solver's
  // cold initialization at IpoptOptions::mu_init), or on the central path at mu_init for the
  // prediction's slacks (LandingWarmStart::central_multipliers). Measured (bench-solve, 40
  // held-out conditions): from the exact solution the central start converges in a few
  // iterations where the cold initialization takes ~20; from a prediction it is far worse
  // (Ipopt 57 vs 25 iterations median, ipm 4/40 converged vs 40/40): a prediction is not
  // feasible, and small barrier multipliers leave no room to restore feasibility.
  void SetMultiplierInit(bool central, double mu_init) {
    central_multipliers_ = central;
    mu_init_ = mu_init;
  }

  const Mlp& Network() const { return mlp_; }
  const std::string& Path() const { return path_; }
  // Formulation fields in which the network's training data differ from the options in use.
  const std::vector<std::string>& FormulationDifferences() const { return differences_; }

 private:
  std::string path_;
  LandingNlpOptions options_;
  Mlp mlp_;
  std::vector<std::string> differences_;
  // Training ranges (Covers): half-widths of roll, pitch, each omega, v_x, v_y; v_z interval.
  bool has_ranges_ = false;
  double roll_max_ = 0.0, pitch_max_ = 0.0, omega_max_ = 0.0, v_xy_max_ = 0.0;
  double v_z_min_ = 0.0, v_z_max_ = 0.0;
  bool central_multipliers_ = false;
  double mu_init_ = 1e-3;
  mutable std::vector<double> y_;
};

}  // namespace landkit::solvers
