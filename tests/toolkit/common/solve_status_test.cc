// The solve status spellings: one snake_case name per value, names parse back, an unknown
// status is a ConfigError listing the valid ones, and which statuses count as solved.
#include "toolkit/common/solve_status.h"

#include <string>

#include <gtest/gtest.h>

#include "tests/common/enum_spelling_check.h"

namespace landkit::common {
namespace {

TEST(SolveStatus, SpellingsAreComplete) {
  landkit::testing::ExpectCompleteSpellings(
      kSolveStatusNames, {SolveStatus::kConverged, SolveStatus::kAcceptable,
                          SolveStatus::kBudgetExceeded, SolveStatus::kInfeasible,
                          SolveStatus::kFailed});
  EXPECT_STREQ(SolveStatusName(SolveStatus::kBudgetExceeded), "budget_exceeded");
  EXPECT_EQ(ParseSolveStatus("infeasible"), SolveStatus::kInfeasible);
}

TEST(SolveStatus, UnknownStatusIsAConfigError) {
  try {
    ParseSolveStatus("no_touchdown", "foot_table.csv: status");
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "foot_table.csv: status: 'no_touchdown' is not one of converged, acceptable, "
              "budget_exceeded, infeasible, failed");
  }
}

TEST(SolveStatus, OnlyConvergedAndAcceptableSucceed) {
  EXPECT_TRUE(SolveSucceeded(SolveStatus::kConverged));
  EXPECT_TRUE(SolveSucceeded(SolveStatus::kAcceptable));
  EXPECT_FALSE(SolveSucceeded(SolveStatus::kBudgetExceeded));
  EXPECT_FALSE(SolveSucceeded(SolveStatus::kInfeasible));
  EXPECT_FALSE(SolveSucceeded(SolveStatus::kFailed));
}

}  // namespace
}  // namespace landkit::common
