#include "util/text_file.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace inspectmap {
namespace {

TEST(TextFile, SplitsCommasAndWhitespace) {
  auto f = SplitFields("1, 2.5 ,3\t4");
  ASSERT_EQ(f.size(), 4u);
  EXPECT_EQ(f[0], "1");
  EXPECT_EQ(f[3], "4");
}

TEST(TextFile, SkipsCommentsAndReportsLineNumbers) {
  test::TempDir dir;
  test::WriteText(dir / "a.txt", "# header\n\n1 2\n3 nan\n");
  TextFileReader reader(dir / "a.txt");
  std::vector<std::string_view> fields;
  ASSERT_TRUE(reader.Next(&fields));
  EXPECT_EQ(reader.line_number(), 3);
  EXPECT_DOUBLE_EQ(reader.ParseDouble(fields[1], 2), 2.0);
  ASSERT_TRUE(reader.Next(&fields));
  EXPECT_EQ(reader.line_number(), 4);
  try {
    reader.ParseDouble(fields[1], 2);
    FAIL() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_NE(std::string(e.what()).find("a.txt:4: column 2"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("not finite"), std::string::npos);
  }
  EXPECT_FALSE(reader.Next(&fields));
}

TEST(TextFile, MissingFileIsInputError) {
  EXPECT_THROW(TextFileReader("/nonexistent/file.txt"), InputError);
}

TEST(TextFile, RejectsGarbageNumbers) {
  test::TempDir dir;
  test::WriteText(dir / "b.csv", "1.0,abc\n");
  TextFileReader reader(dir / "b.csv");
  std::vector<std::string_view> fields;
  ASSERT_TRUE(reader.Next(&fields));
  EXPECT_THROW(reader.ParseDouble(fields[1], 2), InputError);
  EXPECT_THROW(reader.ParseInt(fields[0], 1), InputError);
  EXPECT_EQ(reader.ParseSeconds(fields[0], 1), kNsPerSecond);
  EXPECT_THROW(reader.RequireFields(fields, 3), InputError);
}

// One leading '+' is a sign, as for strtod; more is not a number. (A fuzz finding: a
// field of many '+' recursed once per sign until the stack overflowed.)
TEST(TextFile, PlusSignOnceAndNoMore) {
  test::TempDir dir;
  test::WriteText(dir / "c.csv", "+1.5,++1,+-1,+," + std::string(200000, '+') + "2\n");
  TextFileReader reader(dir / "c.csv");
  std::vector<std::string_view> fields;
  ASSERT_TRUE(reader.Next(&fields));
  ASSERT_EQ(fields.size(), 5u);
  EXPECT_DOUBLE_EQ(reader.ParseDouble(fields[0], 1), 1.5);
  for (int i = 1; i < 5; ++i) {
    try {
      reader.ParseDouble(fields[i], i + 1);
      FAIL() << "accepted column " << i + 1;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("is not a number"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace inspectmap
