// Runs `inspectmap features bench`: exit codes, one-line errors, the output files.
#include <gtest/gtest.h>

#include <string>

#include "cli_runner.h"

namespace inspectmap {
namespace {

using test::RunCli;
using test::Shared;

TEST(FeaturesCli, HelpAndUsageErrors) {
  EXPECT_EQ(RunCli("features --help").code, 0);
  EXPECT_EQ(RunCli("features bench --help").code, 0);
  EXPECT_NE(RunCli("help").out.find("features"), std::string::npos);
  EXPECT_EQ(RunCli("features").code, 2);
  EXPECT_EQ(RunCli("features bench").code, 2);
  EXPECT_EQ(RunCli("features bench --oxford /tmp --features 0").code, 2);
}

TEST(FeaturesCli, BadInputIsOneLineAndExitTwo) {
  test::TempDir dir;
  auto r = RunCli("features bench --oxford " + (dir / "absent").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  r = RunCli("features bench --oxford " + dir.path().string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no Oxford set"), std::string::npos) << r.out;
  IM_REQUIRE_SHARED_DATA("oxford/boat");
  r = RunCli("features bench --oxford " + Shared("oxford") + " --sets boat --methods surf");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown feature method 'surf'"), std::string::npos) << r.out;
}

TEST(FeaturesCli, BenchOnOneSetWritesMarkdownAndCsv) {
  IM_REQUIRE_SHARED_DATA("oxford/boat");
  test::TempDir dir;
  const auto r =
      RunCli("features bench --oxford " + Shared("oxford") +
             " --sets boat --methods orb orb_homogenised --out " + (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| boat | orb_homogenised |"), std::string::npos) << r.out;
  const std::string csv = test::ReadText(dir / "out" / "features_oxford.csv");
  EXPECT_EQ(test::Lines(csv), 11u) << csv;  // header + 2 methods x 5 pairs
  EXPECT_NE(test::ReadText(dir / "out" / "features_oxford.md").find("76.39"), std::string::npos);
}

}  // namespace
}  // namespace inspectmap
