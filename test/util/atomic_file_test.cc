#include "util/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace inspectmap {
namespace {

std::string ReadAll(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, NothingVisibleUntilCommit) {
  test::TempDir dir;
  const auto path = dir / "sub" / "out.txt";
  {
    AtomicFileWriter w(path);
    w.stream() << "hello";
    EXPECT_FALSE(std::filesystem::exists(path));
    EXPECT_TRUE(std::filesystem::exists(w.temp_path()));
    w.Commit();
  }
  EXPECT_EQ(ReadAll(path), "hello");
}

TEST(AtomicFile, AbandonedWriteLeavesNoFile) {
  test::TempDir dir;
  const auto path = dir / "out.txt";
  std::filesystem::path temp;
  {
    AtomicFileWriter w(path);
    temp = w.temp_path();
    w.stream() << "partial";
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_FALSE(std::filesystem::exists(temp));
}

TEST(AtomicFile, ReplacesExistingFile) {
  test::TempDir dir;
  const auto path = dir / "out.txt";
  WriteFileAtomic(path, "one");
  WriteFileAtomic(path, "two");
  EXPECT_EQ(ReadAll(path), "two");
}

}  // namespace
}  // namespace inspectmap
