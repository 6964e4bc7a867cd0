// The fixed-size vectors a learned warm start works with: the network's input (the falling
// condition) and its output (a whole landing plan), plus the metadata that ties both to one
// time grid and formulation of the landing NLP.
//
// Everything is in the HEADING FRAME: LandingSolver solves with the initial yaw removed
// (LandingNlpOptions::heading_frame), so falls that differ only in yaw share one plan, rotated.
// - Input z (kNetworkInputs = 9): [roll, pitch, yaw = 0, omega_B (3), v (3) in the heading
//   frame], the paper's z = [Theta, omega, pdot]. The yaw entry is always 0 (kept so that z has
//   the paper's layout); a normalization must treat its zero spread.
// - Output y: the plan in the heading frame, physical units, column by column:
//   x (12 x N), then c, f, q (each 12 x (N-1)); N = 21 gives 12 * 21 + 36 * 20 = 972 entries,
//   as many as the NLP has variables (t and tau are not part of it: t is the grid, tau follows
//   from q and f).
// - PlanVectorMeta: a JSON object naming the grid (dt), the sizes and every NLP option that
//   changes which plan is optimal; a dataset or a network carries it, and CheckPlanVectorMeta
//   refuses one made for another grid or formulation.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "solvers/planning/landing_nlp.h"

namespace landkit::solvers {

inline constexpr int kNetworkInputs = 9;
inline constexpr int kPlanVectorVersion = 1;

// The condition with its initial yaw removed (yaw 0, v_W rotated by -yaw about z); the removed
// yaw in *yaw if given. The transformation LandingSolver applies when options.heading_frame.
FallCondition HeadingFrameCondition(const FallCondition& world, double* yaw = nullptr);

// z of the condition in the heading frame (see above).
std::array<double, kNetworkInputs> NetworkInput(const FallCondition& world);

// Number of entries of y for these options: 12 N + 36 (N - 1). Requires options.kinematics
// (the full problem; common::ConfigError otherwise).
int PlanVectorSize(const LandingNlpOptions& options);
// y of a plan (x, c, f, q as above). The plan must have q (a full-problem plan) and consistent
// knot counts (common::ConfigError otherwise). Allocates.
std::vector<double> FlattenPlan(const LandingPlan& plan);
// The inverse: the plan of y on the options' grid (t from options.dt; tau zero). Throws
// common::ConfigError if y has the wrong size. Allocates.
LandingPlan UnflattenPlan(std::span<const double> y, const LandingNlpOptions& options);

// {"format": "landkit-plan-vector", "version", "num_knots", "dt", "num_inputs",
//  "num_outputs", "inputs": [names], "formulation": {options that change the optimum}}.
nlohmann::json PlanVectorMeta(const LandingNlpOptions& options);
// Throws common::ConfigError("<what>", "<field>", "...") naming the first field of `meta`
// that is missing or differs from PlanVectorMeta(options); `what` names the file in messages.
void CheckPlanVectorMeta(const nlohmann::json& meta, const LandingNlpOptions& options,
                         const std::string& what);
// The grid part alone (every field but "formulation": format, version, knots, dt, sizes,
// input names): throws as above. A network is refused for another grid; for another
// formulation it is still a start, see FormulationDifferences.
void CheckPlanVectorGrid(const nlohmann::json& meta, const LandingNlpOptions& options,
                         const std::string& what);
// Dotted names of the formulation fields (top level of "formulation") in which `meta` differs
// from the options (missing, extra or another value); empty if none.
std::vector<std::string> FormulationDifferences(const nlohmann::json& meta,
                                                const LandingNlpOptions& options);

}  // namespace landkit::solvers
