#include "toolkit/common/run_context.h"

#include <fstream>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/error.h"

namespace landkit::common {
namespace {

TEST(RunContext, DefaultOutDirIsOutSlashCommand) {
  RunContext ctx("drop", {"landkit", "drop"}, "");
  EXPECT_EQ(ctx.out_dir(), std::filesystem::path("out") / "drop");
  EXPECT_FALSE(ctx.out_dir_explicit());
  EXPECT_EQ(ctx.seed(), kDefaultSeed);
  ASSERT_TRUE(ctx.manifest().seed.has_value());
  EXPECT_EQ(*ctx.manifest().seed, kDefaultSeed);
}

TEST(RunContext, ExplicitOutDirIsCreatedWithParents) {
  testing::TempDir dir;
  const auto out = dir.path() / "a" / "b";
  RunContext ctx("model", {"landkit", "model"}, out, 42);
  EXPECT_TRUE(ctx.out_dir_explicit());
  EXPECT_FALSE(std::filesystem::exists(out));  // nothing is created before it is needed
  EXPECT_EQ(ctx.OutputPath("x.csv"), out / "x.csv");
  EXPECT_TRUE(std::filesystem::is_directory(out));
  ctx.OutputPath("x.csv");
  EXPECT_EQ(ctx.manifest().outputs, std::vector<std::string>{"x.csv"});
}

TEST(RunContext, FileInTheWayIsAConfigError) {
  testing::TempDir dir;
  const auto file = dir.path() / "taken";
  std::ofstream(file) << "x";
  RunContext ctx("model", {}, file);
  EXPECT_THROW(ctx.EnsureOutDir(), ConfigError);
  RunContext below("model", {}, file / "sub");
  EXPECT_THROW(below.EnsureOutDir(), ConfigError);
}

TEST(RunContext, RngIsReproducibleAndStreamsDiffer) {
  RunContext a("x", {}, "", 123), b("x", {}, "", 123), c("x", {}, "", 124);
  auto a0 = a.MakeRng(0), b0 = b.MakeRng(0), a1 = a.MakeRng(1), c0 = c.MakeRng(0);
  int same_ab = 0, same_a1 = 0, same_c = 0;
  for (int i = 0; i < 100; ++i) {
    const auto x = a0();
    same_ab += x == b0();
    same_a1 += x == a1();
    same_c += x == c0();
  }
  EXPECT_EQ(same_ab, 100);
  EXPECT_EQ(same_a1, 0);
  EXPECT_EQ(same_c, 0);
}

TEST(RunContext, HighSeedBitsMatter) {
  RunContext a("x", {}, "", 5), b("x", {}, "", 5 + (1ull << 40));
  EXPECT_NE(a.MakeRng()(), b.MakeRng()());
}

TEST(RunContext, WriteManifestFileRecordsConfigOutputsAndTotalTime) {
  testing::TempDir dir;
  RunContext ctx("solve", {"landkit", "solve", "--seed", "9"}, dir.path() / "o", 9);
  ctx.OutputPath("plan.csv");
  ctx.AddTiming("solve", 0.125);
  ctx.AddVersion("ipopt", "3.11.9");
  const auto path = ctx.WriteManifestFile({{"n", 21}});
  EXPECT_EQ(path, dir.path() / "o" / "manifest.json");
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("command"), "solve");
  EXPECT_EQ(j.at("seed"), 9u);
  EXPECT_EQ(j.at("config").at("n"), 21);
  EXPECT_EQ(j.at("outputs"), nlohmann::json({"plan.csv", "manifest.json"}));
  EXPECT_EQ(j.at("timings_s").at("solve"), 0.125);
  EXPECT_GE(j.at("timings_s").at("total").get<double>(), 0.0);
  EXPECT_EQ(j.at("versions").at("ipopt"), "3.11.9");
  // Writing again does not duplicate "total" in the context's own manifest.
  ctx.WriteManifestFile({{"n", 21}});
  EXPECT_EQ(ctx.manifest().timings_s.size(), 1u);
}

}  // namespace
}  // namespace landkit::common
