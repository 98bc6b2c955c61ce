// inspectmap compare's library side: system specs, patterns, sequences x systems
// tables with medians, spreads, missing and failed runs, on the shared data.
#include "eval/compare.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "support/test_support.h"

namespace inspectmap {
namespace {

using test::SharedDataDir;

std::string Read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The reference shifted by `d` metres along x (ATE rmse exactly d without alignment).
void WriteShifted(const Trajectory& ref, double d, const std::filesystem::path& path) {
  Trajectory est = ref;
  for (TrajectoryPose& p : est.poses) p.world_from_body.translation().x() += d;
  std::filesystem::create_directories(path.parent_path());
  WriteTrajectory(path, est, TrajectoryFormat::kTum);
}

TEST(Compare, SystemSpecsAndPatterns) {
  CompareSystem s = ParseSystemSpec("orb=runs/{seq}/run{run}/f.txt");
  EXPECT_EQ(s.name, "orb");
  EXPECT_EQ(s.pattern, "runs/{seq}/run{run}/f.txt");
  EXPECT_TRUE(s.align.empty());
  s = ParseSystemSpec("mono:sim3=a=b.txt");
  EXPECT_EQ(s.name, "mono");
  EXPECT_EQ(s.align, "sim3");
  EXPECT_EQ(s.pattern, "a=b.txt");
  EXPECT_THROW(ParseSystemSpec("nopattern"), InputError);
  EXPECT_THROW(ParseSystemSpec("=x"), InputError);
  EXPECT_THROW(ParseSystemSpec("x:affine=p"), InputError);
  EXPECT_EQ(ExpandPattern("a/{seq}/{seq}_{run}.txt", "V1", 3), "a/V1/V1_3.txt");
}

TEST(Compare, EurocMediansSpreadMissingFailed) {
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  const std::filesystem::path gt = SharedDataDir() / "euroc/groundtruth";
  test::TempDir dir;
  const Trajectory v101 = ReadTrajectory(gt / "V1_01_easy.txt");
  const Trajectory v102 = ReadTrajectory(gt / "V1_02_medium.txt");
  WriteShifted(v101, 0.01, dir / "good/V1_01_easy/run1.txt");
  WriteShifted(v101, 0.03, dir / "good/V1_01_easy/run2.txt");
  WriteShifted(v101, 0.02, dir / "good/V1_01_easy/run3.txt");
  WriteShifted(v102, 0.05, dir / "good/V1_02_medium/run1.txt");
  WriteShifted(v102, 0.07, dir / "good/V1_02_medium/run2.txt");  // run 3 missing
  test::WriteText(dir / "good/MH_01_easy/run1.txt", "1.0 0 0 0 0 0 0 1\nnot a pose\n");
  WriteShifted(v101, 0.015, dir / "other/V1_01_easy.txt");  // one run, no {run}

  CompareOptions o;
  o.runs = 3;
  o.sequences = {"V1_01_easy", "V1_02_medium", "MH_01_easy"};
  o.eval.align = "none";
  const std::vector<CompareSystem> systems = {
      ParseSystemSpec("good=" + (dir / "good/{seq}/run{run}.txt").string()),
      ParseSystemSpec("other=" + (dir / "other/{seq}.txt").string())};
  const CompareTable t = RunCompare(gt, systems, o);
  ASSERT_EQ(t.cells.size(), 3u);
  const CompareCell& a = t.cells[0][0];
  EXPECT_EQ(a.ok, 3u);
  EXPECT_NEAR(a.median, 0.02, 1e-9);
  EXPECT_NEAR(a.max - a.min, 0.02, 1e-9);
  EXPECT_FALSE(a.best);
  EXPECT_TRUE(t.cells[0][1].best);  // 0.015 < 0.02
  EXPECT_EQ(t.cells[0][1].runs.size(), 1u);
  EXPECT_EQ(t.cells[1][0].ok, 2u);
  EXPECT_NEAR(t.cells[1][0].median, 0.06, 1e-9);
  EXPECT_EQ(t.cells[1][0].runs[2].status, RunStatus::kMissing);
  EXPECT_TRUE(t.cells[1][0].best);
  EXPECT_EQ(t.cells[1][1].status(), RunStatus::kMissing);
  EXPECT_EQ(t.cells[2][0].status(), RunStatus::kFailed);
  EXPECT_NE(t.cells[2][0].runs[0].message.find("run1.txt:2"), std::string::npos)
      << t.cells[2][0].runs[0].message;

  const std::string md = CompareMarkdown(t);
  EXPECT_NE(md.find("| V1_01_easy | 0.0200 (Δ 0.0200) | **0.0150** |"), std::string::npos) << md;
  EXPECT_NE(md.find("| V1_02_medium | **0.0600 (Δ 0.0200) [2/3]** | missing |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| MH_01_easy | failed | missing |"), std::string::npos) << md;
  const std::string csv = CompareCsv(t);
  EXPECT_NE(csv.find("MH_01_easy,good,failed,0,3,,,,,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("V1_01_easy,other,ok,1,1,0.015,"), std::string::npos) << csv;
  EXPECT_NE(CompareLatex(t).find("\\textbf{0.0150}"), std::string::npos);
  EXPECT_NE(CompareLatex(t).find("V1\\_01\\_easy"), std::string::npos);
  EXPECT_NE(CompareHtml(t).find("<b>0.0150</b>"), std::string::npos);
  const std::string summary = CompareSummaryMarkdown(t);
  EXPECT_NE(summary.find("| good | 2/3 | 5/9 | 1 |"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| other | 1/3 | 1/3 | 1 |"), std::string::npos) << summary;

  WriteCompareOutputs(dir / "out", t, o);
  for (const char* f :
       {"table.md", "table.csv", "table.tex", "table.html", "summary.csv", "config.yaml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "out" / f)) << f;
  }
  EXPECT_NE(Read(dir / "out/table.md").find("good / MH_01_easy run 1: failed"), std::string::npos);
}

TEST(Compare, OrbSlam3BaselinesAsWritten) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3");
  test::TempDir refs;
  const std::filesystem::path d = SharedDataDir();
  std::filesystem::copy_file(d / "tum/rgbd_dataset_freiburg1_xyz/groundtruth.txt",
                             refs / "tum_fr1_xyz_first37_rgbd.txt");
  std::filesystem::copy_file(d / "kitti/07_first160/poses_07_first160_from_egusa.txt",
                             refs / "kitti_07_first160_mono.txt");
  std::filesystem::copy_file(d / "kitti/07_first160/times.txt",
                             refs / "kitti_07_first160_mono.times.txt");
  const std::string base = (d / "baselines/orbslam3/{seq}/").string();
  CompareOptions o;
  const CompareTable t =
      RunCompare(refs.path(),
                 {ParseSystemSpec("orb-frames=" + base + "CameraTrajectory.txt"),
                  ParseSystemSpec("orb-kf:sim3=" + base + "KeyFrameTrajectory.txt")},
                 o);
  ASSERT_EQ(t.sequences.size(), 2u);
  EXPECT_EQ(t.sequences[0].name, "kitti_07_first160_mono");
  EXPECT_EQ(t.cells[0][0].status(), RunStatus::kMissing);  // no CameraTrajectory for KITTI
  EXPECT_NEAR(t.cells[0][1].median, 0.325, 0.0005);
  EXPECT_NEAR(t.cells[1][0].median, 0.0054, 0.00005);
  EXPECT_EQ(t.cells[1][1].ok, 1u);
}

TEST(Compare, BadOptionsAndFolders) {
  CompareOptions o;
  o.metric = "ate_best";
  EXPECT_THROW(o.Check(), InputError);
  o = CompareOptions();
  o.runs = 0;
  EXPECT_THROW(o.Check(), InputError);
  EXPECT_THROW(ListSequences("/nonexistent/refs"), InputError);
  test::TempDir empty;
  EXPECT_THROW(ListSequences(empty.path()), InputError);
  test::WriteText(empty / "a.txt", "1 0 0 0 0 0 0 1\n");
  EXPECT_THROW(ListSequences(empty.path(), {"b"}), InputError);
  EXPECT_EQ(ListSequences(empty.path()).size(), 1u);
}

}  // namespace
}  // namespace inspectmap
