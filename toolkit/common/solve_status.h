// How a numerical solve ended: the status vocabulary of the landing solves (the Ipopt adapter,
// the landing solve driver, the controller's plan worker) and of the tables they write (the
// `status` column of foot tables and of bench-solve rows). It sits in common, below the solvers,
// so that the readers of those tables (toolkit/fit) parse the same spellings without depending
// on the solvers; solvers/planning/ipopt_solver.h re-exports it as solvers::SolveStatus.
#pragma once

#include <string_view>

#include "toolkit/common/enum_names.h"

namespace landkit::common {

enum class SolveStatus {
  kConverged,       // the full tolerances were met (Ipopt's "Solve_Succeeded")
  kAcceptable,      // the looser acceptable tolerances were met ("Solved_To_Acceptable_Level")
  kBudgetExceeded,  // time budget or iteration limit reached; x is the best iterate seen
  kInfeasible,      // the solver detected local infeasibility
  kFailed,          // anything else (restoration failure, tiny steps, evaluation error, ...)
};

inline constexpr EnumSpelling<SolveStatus> kSolveStatusNames[] = {
    {SolveStatus::kConverged, "converged"},
    {SolveStatus::kAcceptable, "acceptable"},
    {SolveStatus::kBudgetExceeded, "budget_exceeded"},
    {SolveStatus::kInfeasible, "infeasible"},
    {SolveStatus::kFailed, "failed"},
};

// "converged", "acceptable", "budget_exceeded", "infeasible", "failed".
inline const char* SolveStatusName(SolveStatus status) {
  return EnumName(kSolveStatusNames, status);
}

// The status spelled `text`; throws ConfigError("<what>: 'x' is not one of converged, ...").
inline SolveStatus ParseSolveStatus(std::string_view text, std::string_view what = "status") {
  return ParseEnum(kSolveStatusNames, text, what);
}

// True for the statuses whose solution is usable: converged and acceptable.
constexpr bool SolveSucceeded(SolveStatus status) {
  return status == SolveStatus::kConverged || status == SolveStatus::kAcceptable;
}

}  // namespace landkit::common
