#include "toolkit/common/progress.h"

#include <algorithm>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace landkit::common {
namespace {

TEST(Progress, FormatDuration) {
  EXPECT_EQ(FormatDuration(0.4), "0 s");
  EXPECT_EQ(FormatDuration(12.2), "12 s");
  EXPECT_EQ(FormatDuration(185.0), "3 min 05 s");
  EXPECT_EQ(FormatDuration(2 * 3600.0 + 7 * 60.0), "2 h 07 min");
  EXPECT_EQ(FormatDuration(-1.0), "?");
}

TEST(Progress, LineHasCountPercentRateAndEta) {
  EXPECT_EQ(FormatProgressLine("drops", 120, 1000, 10.0), "drops: 120/1000 (12.0%) 12/s ETA 1 min 13 s");
  // Unknown total: no percentage, no ETA.
  EXPECT_EQ(FormatProgressLine("samples", 50, 0, 2.0), "samples: 50 25/s");
  // No time elapsed yet: no rate.
  EXPECT_EQ(FormatProgressLine("x", 0, 10, 0.0), "x: 0/10 (0.0%)");
  // Done: no ETA.
  EXPECT_EQ(FormatProgressLine("x", 10, 10, 5.0), "x: 10/10 (100.0%) 2/s");
}

TEST(Progress, LogModePrintsOnlyTheFinalLineForShortLoops) {
  std::ostringstream os;
  {
    Progress p("solves", 10, os, /*interactive=*/false, Progress::Options{});
    for (int i = 0; i < 10; ++i) p.Increment();
    p.Finish();
    p.Finish();  // idempotent
  }
  const std::string s = os.str();
  EXPECT_EQ(s.find('\r'), std::string::npos);
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1) << s;
  EXPECT_NE(s.find("solves: 10/10 (100.0%)"), std::string::npos) << s;
  EXPECT_NE(s.find(" in "), std::string::npos) << s;
}

TEST(Progress, InteractiveModeRedrawsInPlace) {
  std::ostringstream os;
  Progress::Options opt;
  opt.tty_interval_s = 0.0;  // print every update
  {
    Progress p("x", 3, os, /*interactive=*/true, opt);
    p.Update(1);
    p.Update(2);
    p.Update(3);
  }  // destructor finishes
  const std::string s = os.str();
  EXPECT_EQ(std::count(s.begin(), s.end(), '\r'), 4) << s;
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 1) << s;
  EXPECT_EQ(s.back(), '\n');
  EXPECT_NE(s.find("x: 3/3"), std::string::npos);
}

TEST(Progress, LogModeRespectsInterval) {
  std::ostringstream os;
  Progress::Options opt;
  opt.log_interval_s = 0.0;
  Progress p("x", 5, os, false, opt);
  for (int i = 1; i <= 5; ++i) p.Update(i);
  p.Finish();
  const std::string s = os.str();
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 6) << s;
}

}  // namespace
}  // namespace landkit::common
