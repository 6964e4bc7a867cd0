#include "toolkit/common/text_file.h"

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/toolkit/common/test_dir.h"
#include "toolkit/common/error.h"

namespace landkit::common {
namespace {

using landkit::testing::TempDir;

TEST(TextFile, ReadsEveryByte) {
  TempDir dir;
  const std::string bytes = std::string("line 1\r\nline 2\n") + '\0' + "tail";
  std::ofstream(dir.path() / "a.txt", std::ios::binary) << bytes;
  EXPECT_EQ(ReadText(dir.path() / "a.txt"), bytes);
  EXPECT_EQ(TryReadText(dir.path() / "a.txt").value(), bytes);
  std::ofstream(dir.path() / "empty.txt");
  EXPECT_EQ(ReadText(dir.path() / "empty.txt"), "");
}

TEST(TextFile, MissingFileOrDirectory) {
  TempDir dir;
  EXPECT_FALSE(TryReadText(dir.path() / "missing.txt").has_value());
  EXPECT_FALSE(TryReadText(dir.path()).has_value());
  try {
    ReadText(dir.path() / "missing.txt");
    ADD_FAILURE() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()), (dir.path() / "missing.txt").string() + ": cannot open file");
  }
  EXPECT_THROW(ReadText(dir.path()), ConfigError);
}

}  // namespace
}  // namespace landkit::common
