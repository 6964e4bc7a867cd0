#include "toolkit/common/enum_names.h"

#include <iostream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace landkit::common {
namespace {

enum class Fruit { kApple, kBloodOrange, kKiwi };
constexpr EnumSpelling<Fruit> kFruitNames[] = {
    {Fruit::kApple, "apple"},
    {Fruit::kBloodOrange, "blood_orange", "blood-orange"},
    {Fruit::kKiwi, "kiwi"},
};

// Captures std::cerr while alive.
class CerrCapture {
 public:
  CerrCapture() : old_(std::cerr.rdbuf(buffer_.rdbuf())) {}
  ~CerrCapture() { std::cerr.rdbuf(old_); }
  std::string text() const { return buffer_.str(); }

 private:
  std::stringstream buffer_;
  std::streambuf* old_;
};

TEST(EnumNames, NamesRoundTrip) {
  for (const auto& s : kFruitNames) {
    EXPECT_EQ(std::string(EnumName(kFruitNames, s.value)), s.name);
    EXPECT_EQ(ParseEnum(kFruitNames, s.name, "--fruit"), s.value);
  }
  EXPECT_EQ(EnumNameList(kFruitNames), "apple, blood_orange, kiwi");
}

TEST(EnumNames, UnknownSpellingListsTheValidOnes) {
  try {
    ParseEnum(kFruitNames, "pear", "--fruit");
    FAIL() << "no exception";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), "--fruit: 'pear' is not one of apple, blood_orange, kiwi");
  }
  EXPECT_FALSE(FindEnum(kFruitNames, "Apple", "--fruit").has_value());  // case matters
  EXPECT_FALSE(FindEnum(kFruitNames, "", "--fruit").has_value());
}

TEST(EnumNames, DeprecatedSpellingWorksWithOneWarning) {
  CerrCapture cerr;
  EXPECT_EQ(ParseEnum(kFruitNames, "blood-orange", "--fruit"), Fruit::kBloodOrange);
  EXPECT_EQ(ParseEnum(kFruitNames, "blood-orange", "--fruit"), Fruit::kBloodOrange);
  EXPECT_EQ(cerr.text(),
            "landkit: warning: --fruit: 'blood-orange' is deprecated, use 'blood_orange'\n");
}

TEST(EnumNames, CanonicalSpellingDoesNotWarn) {
  CerrCapture cerr;
  EXPECT_EQ(ParseEnum(kFruitNames, "blood_orange", "--other"), Fruit::kBloodOrange);
  EXPECT_EQ(cerr.text(), "");
}

}  // namespace
}  // namespace landkit::common
