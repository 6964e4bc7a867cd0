// Tests of the strict YAML reader (toolkit/common/yaml_config.h): typed getters, error
// messages naming file, full key path and line, unknown-key detection.
#include "toolkit/common/yaml_config.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

namespace landkit::common {
namespace {

YamlReader FromText(const std::string& text, const std::string& name = "cfg.yaml") {
  return YamlReader(ParseYamlString(text, name), name);
}

// Runs fn, expects a ConfigError and returns its message ("" if none was thrown).
template <typename Fn>
std::string ErrorOf(Fn&& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlConfig, ReadsEveryType) {
  YamlReader r = FromText(
      "a: 1.5\n"
      "n: -3\n"
      "s: hello\n"
      "b: false\n"
      "v: [1, 2.5, -3e-2]\n"
      "arr: [4, 5]\n"
      "strs: [x, y]\n"
      "child:\n"
      "  x: 2\n"
      "list:\n"
      "  - {k: 1}\n"
      "  - {k: 2}\n");
  EXPECT_EQ(r.Double("a"), 1.5);
  EXPECT_EQ(r.Int("n"), -3);
  EXPECT_EQ(r.String("s"), "hello");
  EXPECT_FALSE(r.Bool("b"));
  EXPECT_EQ(r.Vector3("v"), Eigen::Vector3d(1, 2.5, -3e-2));
  const std::array<double, 2> arr = r.DoubleArray<2>("arr");
  EXPECT_EQ(arr[0], 4.0);
  EXPECT_EQ(arr[1], 5.0);
  EXPECT_EQ(r.StringVector("strs"), (std::vector<std::string>{"x", "y"}));
  YamlReader c = r.Child("child");
  EXPECT_EQ(c.path(), "child");
  EXPECT_EQ(c.DoubleInRange("x", 0.0, 2.0), 2.0);
  std::vector<YamlReader> list = r.ChildList("list");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].Int("k"), 2);
  EXPECT_EQ(list[1].path(), "list[1]");
  list[0].Int("k");
  EXPECT_EQ(r.DoubleOr("absent", 7.0), 7.0);
  EXPECT_EQ(r.IntOr("absent", 3), 3);
  EXPECT_EQ(r.StringOr("absent", "z"), "z");
  EXPECT_TRUE(r.BoolOr("absent", true));
  EXPECT_EQ(r.Keys().front(), "a");
  EXPECT_NO_THROW(r.Finish());
}

TEST(YamlConfig, MessageNamesFileFullKeyAndLine) {
  YamlReader r = FromText(
      "actuators:\n"
      "  knee:\n"
      "    gear_ratio: .nan\n",
      "robot.yaml");
  YamlReader knee = r.Child("actuators").Child("knee");
  EXPECT_EQ(ErrorOf([&] { knee.Double("gear_ratio"); }),
            "robot.yaml: actuators.knee.gear_ratio: expected a finite number, got '.nan' "
            "(line 3)");
}

TEST(YamlConfig, NonFiniteNumbersAreErrors) {
  YamlReader r = FromText("a: .inf\nb: -.inf\nc: .NaN\nd: [1, .nan, 3]\n");
  for (const char* key : {"a", "b", "c"}) {
    const std::string msg = ErrorOf([&] { r.Double(key); });
    EXPECT_NE(msg.find(std::string("cfg.yaml: ") + key + ": expected a finite number"),
              std::string::npos)
        << msg;
  }
  const std::string msg = ErrorOf([&] { r.Vector3("d"); });
  EXPECT_NE(msg.find("cfg.yaml: d[1]: expected a finite number"), std::string::npos) << msg;
}

TEST(YamlConfig, MissingKeyIsAnError) {
  YamlReader r = FromText("motor:\n  kt: 0.05\n");
  YamlReader m = r.Child("motor");
  const std::string msg = ErrorOf([&] { m.Double("resistance"); });
  EXPECT_NE(msg.find("cfg.yaml: motor.resistance: missing key"), std::string::npos) << msg;
  EXPECT_NE(ErrorOf([&] { r.Child("absent"); }).find("absent: missing key"), std::string::npos);
}

TEST(YamlConfig, WrongTypesAreErrors) {
  YamlReader r = FromText(
      "map: {x: 1}\n"
      "seq: [1, 2]\n"
      "word: abc\n"
      "quoted: '1.0'\n"
      "frac: 1.5\n"
      "big: 1e12\n"
      "yes_word: yes\n"
      "null_value:\n"
      "num: 2\n"
      "octal_looking: 010\n"
      "plus: +4\n"
      "huge: 99999999999\n");
  EXPECT_EQ(r.Int("octal_looking"), 10);
  EXPECT_EQ(r.Int("plus"), 4);
  EXPECT_NE(ErrorOf([&] { r.Int("huge"); }).find("huge: expected an integer"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Double("map"); }).find("map: expected a finite number, got a mapping"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Double("seq"); }).find("got a sequence"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Double("word"); }).find("got 'abc'"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Double("quoted"); }).find("quoted: expected a finite number"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Int("frac"); }).find("frac: expected an integer"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Int("big"); }).find("big: expected an integer"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Bool("yes_word"); }).find("expected true or false"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Double("null_value"); }).find("got null"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.String("seq"); }).find("seq: expected a string"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Child("num"); }).find("num: expected a mapping"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Vector3("seq"); }).find("seq: expected 3 numbers, got 2"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.Vector3("num"); }).find("expected a sequence of numbers"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.ChildList("seq"); }).find("seq[0]: expected a mapping"),
            std::string::npos);
}

TEST(YamlConfig, RangeChecks) {
  YamlReader r = FromText("g: 9.81\nneg: -1\nzero: 0\nn: 5\n");
  EXPECT_EQ(r.DoubleInRange("g", 9.81, 9.81), 9.81);  // bounds are inclusive
  const std::string msg = ErrorOf([&] { r.DoubleInRange("g", 0.0, 5.0); });
  EXPECT_NE(msg.find("cfg.yaml: g: expected a number in [0, 5], got 9.81"), std::string::npos)
      << msg;
  EXPECT_NE(ErrorOf([&] { r.PositiveDouble("neg"); }).find("expected a positive number"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.PositiveDouble("zero"); }).find("expected a positive number"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { r.IntInRange("n", 0, 4); }).find("expected an integer in [0, 4]"),
            std::string::npos);
  EXPECT_EQ(r.IntInRange("n", 5, 5), 5);
}

TEST(YamlConfig, FinishReportsUnknownKeys) {
  {
    YamlReader r = FromText("a: 1\ntypo: 2\n");
    r.Double("a");
    const std::string msg = ErrorOf([&] { r.Finish(); });
    EXPECT_EQ(msg, "cfg.yaml: typo: unknown key (line 2)");
  }
  {
    // A child whose keys were only partly read: the unread one is named with its full path.
    YamlReader r = FromText("motor:\n  kt: 1\n  extra: 2\n");
    YamlReader m = r.Child("motor");
    m.Double("kt");
    EXPECT_EQ(ErrorOf([&] { r.Finish(); }), "cfg.yaml: motor.extra: unknown key (line 3)");
    EXPECT_EQ(ErrorOf([&] { m.Finish(); }), "cfg.yaml: motor.extra: unknown key (line 3)");
  }
  {
    // A mapping that was never opened is unknown as a whole.
    YamlReader r = FromText("a: 1\nblock:\n  x: 1\n");
    r.Double("a");
    EXPECT_EQ(ErrorOf([&] { r.Finish(); }), "cfg.yaml: block: unknown key (line 2)");
  }
  {
    // Elements of a child list are checked too.
    YamlReader r = FromText("list:\n  - {k: 1}\n  - {k: 2, junk: 3}\n");
    for (YamlReader& e : r.ChildList("list")) e.Int("k");
    EXPECT_NE(ErrorOf([&] { r.Finish(); }).find("cfg.yaml: list[1].junk: unknown key"),
              std::string::npos);
  }
  {
    // Has() does not count as reading.
    YamlReader r = FromText("a: 1\n");
    EXPECT_TRUE(r.Has("a"));
    EXPECT_FALSE(r.Has("b"));
    EXPECT_NE(ErrorOf([&] { r.Finish(); }).find("a: unknown key"), std::string::npos);
  }
}

TEST(YamlConfig, ParseErrorsNameFileAndLine) {
  const std::string msg = ErrorOf([] { ParseYamlString("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml"); });
  EXPECT_EQ(msg.rfind("bad.yaml:", 0), 0u) << msg;
  EXPECT_NE(msg.find("YAML parse error"), std::string::npos) << msg;
  const std::string dup = ErrorOf([] { ParseYamlString("a: 1\nb: 2\na: 3\n", "dup.yaml"); });
  EXPECT_EQ(dup.rfind("dup.yaml:3:", 0), 0u) << dup;
  EXPECT_NE(dup.find("duplicate key 'a'"), std::string::npos) << dup;
  EXPECT_NE(ErrorOf([] { YamlReader(ParseYamlString("[1, 2]", "list.yaml"), "list.yaml"); })
                .find("list.yaml: expected a mapping"),
            std::string::npos);
}

TEST(YamlConfig, LoadsFilesAndNamesThem) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("landkit_yaml_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string good = (dir / "good.yaml").string();
  const std::string bad = (dir / "bad.yaml").string();
  std::ofstream(good) << "x: 2.5\n";
  std::ofstream(bad) << "x: {\n";
  YamlReader r = YamlReader::FromFile(good);
  EXPECT_EQ(r.file(), good);
  EXPECT_EQ(r.Double("x"), 2.5);
  r.Finish();
  EXPECT_NE(ErrorOf([&] { YamlReader::FromFile(bad); }).find(bad + ":"), std::string::npos);
  const std::string missing = (dir / "nope.yaml").string();
  EXPECT_EQ(ErrorOf([&] { YamlReader::FromFile(missing); }), missing + ": cannot open file");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace landkit::common
