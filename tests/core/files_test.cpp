#include "coactive/core/files.h"

#include <gtest/gtest.h>

#include "test_support.h"

namespace coactive {
namespace {

std::size_t entries(const std::filesystem::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& entry : std::filesystem::directory_iterator(dir)) ++n;
  return n;
}

TEST(Files, FileProblemSaysWhatAPathIsInstead) {
  testing::TempDir dir;
  const auto file = dir.path() / "mesh.stl";
  write_file_atomically(file, "solid x\nendsolid x\n", "--out");
  EXPECT_EQ(file_problem(file), "");
  EXPECT_EQ(file_problem(dir.path()), "is a directory");
  EXPECT_EQ(file_problem(dir.path() / "missing.stl"), "does not exist");
  EXPECT_EQ(file_problem("/dev/null"), "is not a regular file (a device, a pipe or a socket)");
}

TEST(Files, AtomicWriteCreatesAndReplacesWholeFiles) {
  testing::TempDir dir;
  const auto path = dir.path() / "out.json";
  write_file_atomically(path, "{\"a\": 1}\n", "--out");
  EXPECT_EQ(testing::read_text(path), "{\"a\": 1}\n");
  write_file_atomically(path, "{\"b\": 2}\n", "--out");
  EXPECT_EQ(testing::read_text(path), "{\"b\": 2}\n");
  EXPECT_EQ(entries(dir.path()), 1u) << "no temporary file is left beside it";
}

TEST(Files, AtomicWriteRefusesWhatIsNotAWritableFileAndKeepsTheOld) {
  testing::TempDir dir;
  COACTIVE_EXPECT_INPUT_ERROR(write_file_atomically(dir.path(), "x", "--out"), "--out: is a directory");
  COACTIVE_EXPECT_INPUT_ERROR(write_file_atomically(dir.path() / "missing" / "out.json", "x", "--out"),
                              "out\\.json: --out: cannot open the file for writing");
  EXPECT_EQ(entries(dir.path()), 0u);
  // A device is written in place (it cannot be replaced by a rename).
  EXPECT_NO_THROW(write_file_atomically("/dev/null", "x", "--out"));
}

}  // namespace
}  // namespace coactive
