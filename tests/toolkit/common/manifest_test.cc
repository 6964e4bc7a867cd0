#include "toolkit/common/manifest.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/build_info.h"
#include "toolkit/common/error.h"

namespace landkit::common {
namespace {

Manifest Example() {
  Manifest m = MakeManifest("drop", {"landkit", "drop", "--seed", "7"});
  m.seed = 7;
  m.config = {{"height", 1.5}, {"world", {{"mu", 0.75}}}};
  m.timings_s = {{"setup", 0.25}, {"run", 1.5}};
  m.versions.emplace_back("ipopt", "3.11.9");
  m.outputs = {"drop.csv", "manifest.json"};
  m.results = {{"outcome", "success"}};
  return m;
}

TEST(Manifest, JsonHasEveryField) {
  const nlohmann::ordered_json j = ManifestToJson(Example());
  EXPECT_EQ(j.at("format_version"), kManifestFormatVersion);
  EXPECT_EQ(j.at("command"), "drop");
  EXPECT_EQ(j.at("command_line"), nlohmann::json({"landkit", "drop", "--seed", "7"}));
  EXPECT_FALSE(j.at("working_directory").get<std::string>().empty());
  EXPECT_EQ(j.at("started_utc").get<std::string>().size(), std::string("2026-12-14T19:00:00Z").size());
  EXPECT_EQ(j.at("started_utc").get<std::string>().back(), 'Z');
  EXPECT_FALSE(j.at("git_revision").get<std::string>().empty());
  EXPECT_EQ(j.at("build").at("type"), GetBuildInfo().build_type);
  EXPECT_EQ(j.at("seed"), 7u);
  EXPECT_EQ(j.at("config").at("world").at("mu"), 0.75);
  EXPECT_EQ(j.at("timings_s").at("run"), 1.5);
  EXPECT_EQ(j.at("versions").at("landkit"), GetBuildInfo().landkit_version);
  EXPECT_TRUE(j.at("versions").contains("eigen"));
  EXPECT_EQ(j.at("versions").at("ipopt"), "3.11.9");
  EXPECT_EQ(j.at("outputs").size(), 2u);
  EXPECT_EQ(j.at("results").at("outcome"), "success");
}

TEST(Manifest, KeysKeepDocumentedOrder) {
  const nlohmann::ordered_json j = ManifestToJson(Example());
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  const std::vector<std::string> expected = {
      "format_version", "command", "command_line", "working_directory", "started_utc",
      "git_revision",   "build",   "seed",         "config",            "timings_s",
      "versions",       "outputs", "results"};
  EXPECT_EQ(keys, expected);
}

TEST(Manifest, SeedIsNullWhenAbsent) {
  Manifest m = MakeManifest("model", {"landkit", "model"});
  EXPECT_TRUE(ManifestToJson(m).at("seed").is_null());
}

TEST(Manifest, LargeSeedIsExact) {
  Manifest m = MakeManifest("x", {});
  m.seed = 18446744073709551557ull;
  EXPECT_EQ(ManifestToJson(m).at("seed").get<std::uint64_t>(), 18446744073709551557ull);
}

TEST(Manifest, GitRevisionIsAHashOrUnknown) {
  const std::string rev = GetBuildInfo().git_revision;
  if (rev == "unknown") GTEST_SKIP() << "built without git";
  const std::string hash = rev.substr(0, rev.find('-'));
  EXPECT_EQ(hash.size(), 40u) << rev;
  EXPECT_EQ(hash.find_first_not_of("0123456789abcdef"), std::string::npos) << rev;
  const std::string suffix = rev.substr(hash.size());
  EXPECT_TRUE(suffix.empty() || suffix == "-dirty") << rev;
}

TEST(Manifest, WriteAndParseBack) {
  testing::TempDir dir;
  const auto path = dir.path() / "manifest.json";
  WriteManifest(path, Example());
  std::ifstream in(path);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j.at("command"), "drop");
  EXPECT_EQ(j.at("seed"), 7u);
  EXPECT_EQ(j.at("config").at("height"), 1.5);
}

TEST(Manifest, DoublesRoundTrip) {
  testing::TempDir dir;
  const auto path = dir.path() / "manifest.json";
  Manifest m = Example();
  m.config = {{"x", 0.1 + 0.2}};
  WriteManifest(path, m);
  std::ifstream in(path);
  EXPECT_EQ(nlohmann::json::parse(in).at("config").at("x").get<double>(), 0.1 + 0.2);
}

TEST(Manifest, UnwritablePathThrowsConfigError) {
  testing::TempDir dir;
  EXPECT_THROW(WriteManifest(dir.path() / "no" / "manifest.json", Example()), ConfigError);
}

}  // namespace
}  // namespace landkit::common
