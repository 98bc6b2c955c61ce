// eval outputs: metrics.json, CSVs, report.md/html, config.yaml, plots (when
// matplotlib is present) and the plots-skipped path.
#include "eval/report.h"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/test_support.h"

namespace inspectmap {
namespace {

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

EvalResult SmallResult(EvalOptions* o) {
  Trajectory ref, est;
  for (int i = 0; i < 40; ++i) {
    const double a = 0.15 * i;
    const SE3 p(SO3::Exp(Eigen::Vector3d(0, 0, a)),
                Eigen::Vector3d(std::cos(a), std::sin(a), 0.01 * i));
    ref.poses.push_back({i * 50'000'000LL, p, {}, {}, {}});
    SE3 q = p;
    q.translation() += Eigen::Vector3d(0.01 * std::sin(3.0 * i), 0.005, 0);
    est.poses.push_back({i * 50'000'000LL, q, {}, {}, {}});
  }
  o->rpe_deltas = {1, 5, 100};  // 100 frames: n/a
  return Evaluate(ref, est, *o);
}

TEST(Report, Base64) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(Base64Encode(std::string("\xff\x00\x10", 3)), "/wAQ");
  EXPECT_EQ(HtmlEscape("<a&\"b\">"), "&lt;a&amp;&quot;b&quot;&gt;");
}

TEST(Report, WritesEverythingAndSaysPlotsWereSkipped) {
  EvalOptions o;
  const EvalResult r = SmallResult(&o);
  test::TempDir dir;
  ReportOptions ro;
  ro.python = "/nonexistent/python3";
  const EvalOutputs out =
      WriteEvalOutputs(dir.path(), r, {"gt.txt", "est.txt", "TUM", "TUM"}, o, ro);
  EXPECT_FALSE(out.plots_drawn);
  EXPECT_NE(out.plots_note.find("not found"), std::string::npos);
  for (const char* f : {"metrics.json", "pose_errors.csv", "rpe_errors.csv", "report.md",
                        "report.html", "config.yaml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / f)) << f;
  }
  // No temporary files left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  const nlohmann::json j = nlohmann::json::parse(Read(dir / "metrics.json"));
  EXPECT_NEAR(j["ate"]["translation_m"]["rmse"].get<double>(), r.ate_trans_m.rmse, 1e-15);
  EXPECT_EQ(j["rpe"].size(), 3u);
  EXPECT_TRUE(j["rpe"][2]["translation_m"]["rmse"].is_null());  // n/a, not 0
  EXPECT_TRUE(j["drift"]["translation_percent"].is_null());
  EXPECT_EQ(j["association"]["matched"].get<int>(), 40);
  // CSV: header + one row per pose / pair.
  const std::string csv = Read(dir / "pose_errors.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 41);
  const std::string rpe = Read(dir / "rpe_errors.csv");
  EXPECT_EQ(std::count(rpe.begin(), rpe.end(), '\n'), 1 + 39 + 35);
  EXPECT_NE(Read(dir / "report.html").find("Plots skipped"), std::string::npos);
  EXPECT_NE(Read(dir / "report.md").find("n/a"), std::string::npos);
  // config.yaml is the effective configuration and reads back.
  EvalOptions back;
  ReadOptionsFile(dir / "config.yaml", "", &back);
  EXPECT_EQ(back.rpe_deltas, o.rpe_deltas);
  // The terminal summary shows n/a explicitly.
  const std::string summary = FormatEvalSummary(r, {"gt.txt", "est.txt", "TUM", "TUM"});
  EXPECT_NE(summary.find("RPE 100 frames trans rmse [m]  n/a"), std::string::npos) << summary;
}

TEST(Report, PlotsWithMatplotlib) {
  std::string output;
  if (RunProgram({"/usr/bin/python3", "-c", "import numpy, matplotlib"}, &output) != 0) {
    GTEST_SKIP() << "/usr/bin/python3 with numpy and matplotlib not available";
  }
  EvalOptions o;
  const EvalResult r = SmallResult(&o);
  test::TempDir dir;
  ReportOptions ro;
  ro.python = "/usr/bin/python3";
  const EvalOutputs out = WriteEvalOutputs(dir.path(), r, {"gt.txt", "est.txt", "", ""}, o, ro);
  ASSERT_TRUE(out.plots_drawn) << out.plots_note;
  for (const char* f : {"trajectory_top.png", "trajectory_side.png", "error_colour.png",
                        "error_time.png", "rpe_box.png"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "plots" / f)) << f;
  }
  const std::string html = Read(dir / "report.html");
  // Five embedded PNGs (base64 of the PNG signature starts "iVBORw0KGgo").
  size_t count = 0;
  for (size_t p = html.find("data:image/png;base64,iVBORw0KGgo"); p != std::string::npos;
       p = html.find("data:image/png;base64,iVBORw0KGgo", p + 1)) {
    ++count;
  }
  EXPECT_EQ(count, 5u);
  EXPECT_NE(Read(dir / "report.md").find("plots/trajectory_top.png"), std::string::npos);
}

TEST(Report, RunProgramReportsExitCodes) {
  std::string out;
  EXPECT_EQ(RunProgram({"/bin/sh", "-c", "echo hi; exit 3"}, &out), 3);
  EXPECT_EQ(out, "hi\n");
  EXPECT_EQ(RunProgram({"/nonexistent/prog"}, &out), -1);
}

}  // namespace
}  // namespace inspectmap
