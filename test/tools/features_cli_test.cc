// Runs `inspectmap features bench|detect|match`: exit codes, one-line errors, the
// output files (JSON contents, PNGs).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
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
  EXPECT_EQ(RunCli("features detect --help").code, 0);
  EXPECT_EQ(RunCli("features match --help").code, 0);
  EXPECT_EQ(RunCli("features detect --out /tmp/x").code, 2);       // no image
  EXPECT_EQ(RunCli("features match a.png --out /tmp/x").code, 2);  // one image
  EXPECT_EQ(RunCli("features match a.png b.png c.png --out /tmp/x").code, 2);
}

constexpr const char* kEuroc0 = "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273262142976.png";
constexpr const char* kEuroc1 = "euroc/V1_01_easy_first95/mav0/cam0/data/1403715273312143104.png";

nlohmann::json ReadJson(const std::filesystem::path& p) {
  return nlohmann::json::parse(test::ReadText(p));
}

bool IsPng(const std::filesystem::path& p) { return test::ReadText(p).rfind("\x89PNG", 0) == 0; }

TEST(FeaturesCli, DetectWritesJsonAndPngPerImage) {
  IM_REQUIRE_SHARED_DATA(kEuroc0);
  IM_REQUIRE_SHARED_DATA("oxford/boat/img1.pgm");
  test::TempDir dir;
  const std::string images = Shared(kEuroc0) + " " + Shared("oxford/boat/img1.pgm");
  auto r = RunCli("features detect " + images + " --out " + (dir / "horb").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto j = ReadJson(dir / "horb" / "img1.json");
  EXPECT_EQ(j["detector"], "horb");
  EXPECT_EQ(j["width"], 850);
  EXPECT_GE(j["keypoints"].size(), 900u);
  EXPECT_LE(j["keypoints"].size(), 1100u);
  for (const auto& k : j["keypoints"]) {
    ASSERT_GE(k["x"].get<double>(), 0);
    ASSERT_LT(k["x"].get<double>(), 850);
    ASSERT_GE(k["octave"].get<int>(), 0);
  }
  EXPECT_TRUE(IsPng(dir / "horb" / "img1.png"));
  EXPECT_TRUE(IsPng(dir / "horb" / "1403715273262142976.png"));
  // FAST with a budget, and lines.
  r = RunCli("features detect " + Shared(kEuroc0) + " --detector fast --features 150 --out " +
             (dir / "fast").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(ReadJson(dir / "fast" / "1403715273262142976.json")["keypoints"].size(), 150u);
  r = RunCli("features detect " + Shared(kEuroc0) + " --detector lsd --out " +
             (dir / "lsd").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto lines = ReadJson(dir / "lsd" / "1403715273262142976.json")["lines"];
  EXPECT_GE(lines.size(), 60u);
  EXPECT_LE(lines.size(), 150u);  // the line default
  for (const auto& l : lines) ASSERT_GE(l["length"].get<double>(), 20.0);
  EXPECT_TRUE(IsPng(dir / "lsd" / "1403715273262142976.png"));
}

TEST(FeaturesCli, MatchWritesMatchesWithTheFilterVerdict) {
  IM_REQUIRE_SHARED_DATA("oxford/graf/img2.ppm");
  IM_REQUIRE_SHARED_DATA(kEuroc1);
  test::TempDir dir;
  const std::string graf = Shared("oxford/graf/img1.ppm") + " " + Shared("oxford/graf/img2.ppm");
  auto r = RunCli("features match " + graf + " --filter homography --out " + (dir / "h").string());
  ASSERT_EQ(r.code, 0) << r.out;
  auto j = ReadJson(dir / "h" / "matches.json");
  EXPECT_EQ(j["filter"], "homography");
  ASSERT_GT(j["matches"].size(), 100u);
  int kept = 0;
  for (const auto& m : j["matches"]) {
    ASSERT_LT(m["i"].get<size_t>(), j["keypoints1"].size());
    ASSERT_LT(m["j"].get<size_t>(), j["keypoints2"].size());
    kept += m["kept"].get<bool>();
  }
  EXPECT_EQ(j["kept"].get<int>(), kept);
  EXPECT_GT(kept, 0.8 * j["matches"].size());  // graf 1-2 is an easy pair
  EXPECT_TRUE(IsPng(dir / "h" / "matches.png"));
  // KLT between two EuRoC frames (the MAV stands still: every match stays put).
  r = RunCli("features match " + Shared(kEuroc0) + " " + Shared(kEuroc1) +
             " --detector fast --features 150 --out " + (dir / "klt").string());
  ASSERT_EQ(r.code, 0) << r.out;
  j = ReadJson(dir / "klt" / "matches.json");
  EXPECT_GE(j["matches"].size(), 140u);
  for (const auto& m : j["matches"]) {
    const auto& a = j["keypoints1"][m["i"].get<size_t>()];
    const auto& b = j["keypoints2"][m["j"].get<size_t>()];
    ASSERT_NEAR(a["x"].get<double>(), b["x"].get<double>(), 0.5);
    ASSERT_NEAR(a["y"].get<double>(), b["y"].get<double>(), 0.5);
  }
  // Lines: LBD + geometry, no filter.
  r = RunCli("features match " + Shared(kEuroc0) + " " + Shared(kEuroc1) +
             " --detector lsd --out " + (dir / "lines").string());
  ASSERT_EQ(r.code, 0) << r.out;
  j = ReadJson(dir / "lines" / "matches.json");
  EXPECT_EQ(j["filter"], "none");
  EXPECT_GT(j["matches"].size(), 0.6 * j["lines1"].size());
  // GMS on nearest neighbours.
  r = RunCli("features match " + graf + " --filter gms --features 3000 --out " +
             (dir / "gms").string());
  ASSERT_EQ(r.code, 0) << r.out;
  j = ReadJson(dir / "gms" / "matches.json");
  EXPECT_GT(j["kept"].get<int>(), 300);
  EXPECT_LT(j["kept"].get<int>(), static_cast<int>(j["matches"].size()));
}

TEST(FeaturesCli, DetectAndMatchBadInput) {
  test::TempDir dir;
  auto r =
      RunCli("features detect " + (dir / "absent.png").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  EXPECT_NE(r.out.find("absent.png"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "o"));  // nothing half-written
  test::WriteText(dir / "broken.png", "not a png");
  r = RunCli("features detect " + (dir / "broken.png").string() + " --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  IM_REQUIRE_SHARED_DATA(kEuroc1);
  r = RunCli("features detect " + Shared(kEuroc0) + " --detector sift --out " +
             (dir / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("detector"), std::string::npos) << r.out;
  r = RunCli("features detect " + Shared(kEuroc0) + " " + Shared(kEuroc0) + " --out " +
             (dir / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("share the output name"), std::string::npos) << r.out;
  const std::string pair = Shared(kEuroc0) + " " + Shared(kEuroc1);
  r = RunCli("features match " + pair + " --filter lmeds --out " + (dir / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("filter"), std::string::npos) << r.out;
  r = RunCli("features match " + pair + " --detector lsd --filter gms --out " +
             (dir / "o").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  // An existing, non-empty output folder needs --force.
  test::WriteText(dir / "full" / "x.txt", "x");
  r = RunCli("features match " + pair + " --out " + (dir / "full").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("--force"), std::string::npos) << r.out;
  r = RunCli("features match " + pair + " --out " + (dir / "full").string() + " --force");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "full" / "matches.json"));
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
  r = RunCli("features bench --oxford " + Shared("oxford") +
             " --sets boat --methods orb_homogenised_k");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  r = RunCli("features bench --oxford " + Shared("oxford") + " --sets boat --methods orb+lmeds");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("unknown mismatch elimination"), std::string::npos) << r.out;
}

TEST(FeaturesCli, BenchOnOneSetWritesMarkdownAndCsv) {
  IM_REQUIRE_SHARED_DATA("oxford/boat");
  test::TempDir dir;
  const auto r =
      RunCli("features bench --oxford " + Shared("oxford") +
             " --sets boat --methods orb orb_homogenised orb+gms orb_homogenised_harris_k2 --out " +
             (dir / "out").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| boat | orb_homogenised |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| boat | orb+gms |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| boat | orb_homogenised_harris_k2 |"), std::string::npos) << r.out;
  const std::string csv = test::ReadText(dir / "out" / "features_oxford.csv");
  EXPECT_EQ(test::Lines(csv), 21u) << csv;  // header + 4 methods x 5 pairs
  // GMS rows start from all nearest neighbours (1000 of 1000 keypoints).
  EXPECT_NE(csv.find("boat,orb+gms,1-2,"), std::string::npos) << csv;
  EXPECT_NE(test::ReadText(dir / "out" / "features_oxford.md").find("76.39"), std::string::npos);
}

}  // namespace
}  // namespace inspectmap
