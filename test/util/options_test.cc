#include "util/options.h"

#include <gtest/gtest.h>

#include "support/test_support.h"

namespace inspectmap {
namespace {

struct InnerOptions {
  int count = 3;  // number of things
  void Visit(OptionVisitor& v) { v.Field("count", &count, "number of things"); }
};

struct DemoOptions {
  double max_gap_s = 0.02;   // [s]
  bool enabled = true;
  std::string name = "x";
  std::vector<double> values = {1.0, 2.0};
  InnerOptions inner;
  void Visit(OptionVisitor& v) {
    v.Field("max_gap_s", &max_gap_s, "largest gap [s]");
    v.Field("enabled", &enabled, "switch");
    v.Field("name", &name, "a name");
    v.Field("values", &values, "numbers");
    v.Section("inner", &inner);
  }
  void Check() const {
    CheckOption(max_gap_s > 0.0, "max_gap_s", "must be > 0");
    CheckOption(inner.count >= 0, "inner.count", "must be >= 0");
  }
};

TEST(Options, ReadsKnownKeysAndKeepsDefaults) {
  test::TempDir dir;
  test::WriteText(dir / "c.yaml", "max_gap_s: 0.05\ninner:\n  count: 7\n");
  DemoOptions o;
  ReadOptionsFile(dir / "c.yaml", "", &o);
  EXPECT_DOUBLE_EQ(o.max_gap_s, 0.05);
  EXPECT_EQ(o.inner.count, 7);
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.name, "x");
}

TEST(Options, UnknownKeyNamesKeyFileAndLine) {
  test::TempDir dir;
  test::WriteText(dir / "c.yaml", "max_gap_s: 0.05\nmax_gapp: 1\n");
  DemoOptions o;
  try {
    ReadOptionsFile(dir / "c.yaml", "", &o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("c.yaml:2: unknown option 'max_gapp'"), std::string::npos)
        << e.what();
  }
}

TEST(Options, UnknownNestedKeyAndWrongType) {
  test::TempDir dir;
  test::WriteText(dir / "n.yaml", "inner:\n  cout: 2\n");
  DemoOptions o;
  try {
    ReadOptionsFile(dir / "n.yaml", "", &o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown option 'inner.cout'"), std::string::npos)
        << e.what();
  }
  test::WriteText(dir / "t.yaml", "enabled: maybe\n");
  try {
    ReadOptionsFile(dir / "t.yaml", "", &o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.yaml:1: option 'enabled' must be a boolean"),
              std::string::npos)
        << e.what();
  }
}

TEST(Options, CheckRejectsBadValues) {
  test::TempDir dir;
  test::WriteText(dir / "c.yaml", "max_gap_s: -1\n");
  DemoOptions o;
  EXPECT_THROW(ReadOptionsFile(dir / "c.yaml", "", &o), InputError);
}

TEST(Options, InvalidYamlNamesLine) {
  test::TempDir dir;
  test::WriteText(dir / "bad.yaml", "a: 1\nb: [1, 2\n");
  DemoOptions o;
  try {
    ReadOptionsFile(dir / "bad.yaml", "", &o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir / "bad.yaml").string());
    EXPECT_GT(e.line(), 0);
  }
}

TEST(Options, WrittenYamlReadsBackIdentically) {
  DemoOptions o;
  o.max_gap_s = 0.125;
  o.name = "with \"quotes\"";
  o.values = {0.1, -3.0};
  o.inner.count = 11;
  const std::string yaml = OptionsToYaml(o);
  auto reader = YamlOptionReader::FromString(yaml, "effective");
  DemoOptions back;
  back.Visit(*reader);
  reader->Finish();
  EXPECT_DOUBLE_EQ(back.max_gap_s, 0.125);
  EXPECT_EQ(back.name, o.name);
  EXPECT_EQ(back.values, o.values);
  EXPECT_EQ(back.inner.count, 11);
  EXPECT_NE(yaml.find("# largest gap [s]"), std::string::npos);
}

}  // namespace
}  // namespace inspectmap
