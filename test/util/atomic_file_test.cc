#include "util/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/test_support.h"
#include "util/error.h"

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

TEST(AtomicOutputDir, AppearsOnlyOnCommit) {
  test::TempDir dir;
  const auto out = dir / "run";
  {
    AtomicOutputDir d(out, false);
    WriteFileAtomic(d.temp_path() / "a.txt", "1");
    EXPECT_FALSE(std::filesystem::exists(out));
    d.Commit();
  }
  EXPECT_EQ(ReadAll(out / "a.txt"), "1");
  {
    AtomicOutputDir abandoned(out / "sub", false);
    WriteFileAtomic(abandoned.temp_path() / "b.txt", "2");
  }
  EXPECT_FALSE(std::filesystem::exists(out / "sub"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(out), {}), 1);
}

TEST(AtomicOutputDir, RefusesNonEmptyFolderUnlessReplacing) {
  test::TempDir dir;
  const auto out = dir / "run";
  WriteFileAtomic(out / "old.txt", "old");
  EXPECT_THROW({ AtomicOutputDir refused(out, false); }, InputError);
  AtomicOutputDir d(out, true);
  WriteFileAtomic(d.temp_path() / "new.txt", "new");
  d.Commit();
  EXPECT_FALSE(std::filesystem::exists(out / "old.txt"));
  EXPECT_EQ(ReadAll(out / "new.txt"), "new");
  std::filesystem::create_directories(dir / "empty");
  EXPECT_NO_THROW({ AtomicOutputDir empty(dir / "empty", false); });
}

}  // namespace
}  // namespace inspectmap
