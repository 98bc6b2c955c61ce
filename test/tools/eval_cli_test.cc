// Runs `inspectmap eval` and `inspectmap compare`: exit codes, one-line errors, the
// output folder and the numbers on the shared ORB-SLAM3 baselines.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_runner.h"

namespace inspectmap {
namespace {

using test::CliResult;
using test::Lines;
using test::RunCli;
using test::Shared;
std::string Read(const std::filesystem::path& p) { return test::ReadText(p); }

TEST(EvalCli, HelpAndUsageErrors) {
  EXPECT_EQ(RunCli("eval --help").code, 0);
  EXPECT_EQ(RunCli("compare --help").code, 0);
  EXPECT_NE(RunCli("help").out.find("compare"), std::string::npos);
  EXPECT_EQ(RunCli("eval").code, 2);
  EXPECT_EQ(RunCli("eval --ref a.txt").code, 2);
  EXPECT_EQ(RunCli("compare --ref-dir /tmp").code, 2);
}

TEST(EvalCli, BadInputIsOneLineAndExitTwo) {
  test::TempDir dir;
  test::WriteText(dir / "gt.txt",
                  "1.0 0 0 0 0 0 0 1\n1.1 1 0 0 0 0 0 1\n1.2 2 1 0 0 0 0 1\n1.3 3 1 1 0 0 0 1\n");
  test::WriteText(dir / "far.txt",
                  "100.0 0 0 0 0 0 0 1\n100.1 1 0 0 0 0 0 1\n100.2 2 1 0 0 0 0 1\n");
  test::WriteText(dir / "bad.txt", "1.0 0 0 0 0 0 0 1\n1.1 nan 0 0 0 0 0 1\n");
  const std::string gt = (dir / "gt.txt").string();
  CliResult r = RunCli("eval --ref " + gt + " --est " + (dir / "far.txt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.out), 1u) << r.out;
  EXPECT_NE(r.out.find("no time overlap"), std::string::npos) << r.out;
  r = RunCli("eval --ref " + gt + " --est " + (dir / "bad.txt").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.out), 1u) << r.out;
  EXPECT_NE(r.out.find("bad.txt:2"), std::string::npos) << r.out;
  r = RunCli("eval --ref " + gt + " --est " + gt + " --align affine");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("option 'align'"), std::string::npos) << r.out;
  r = RunCli("eval --ref " + gt + " --est " + gt + " --est-body-from-cam '1 2 3'");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.out), 1u) << r.out;
  // Self-evaluation works (n/a metrics stay n/a).
  r = RunCli("eval --ref " + gt + " --est " + gt + " --align se3");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("KITTI drift trans [%]          n/a"), std::string::npos) << r.out;
}

TEST(EvalCli, OrbSlam3TumWritesReportsAndSkipsPlotsWithoutPython) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3/tum_fr1_xyz_first37_rgbd");
  test::TempDir dir;
  const CliResult r =
      RunCli("eval --ref " + Shared("tum/rgbd_dataset_freiburg1_xyz/groundtruth.txt") + " --est " +
                 Shared("baselines/orbslam3/tum_fr1_xyz_first37_rgbd/CameraTrajectory.txt") +
                 " --rpe-delta 1,5 --out " + (dir / "out").string(),
             "INSPECTMAP_PYTHON=/nonexistent/python3");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ATE trans rmse [m]             0.0054"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("ORB-SLAM3 CameraTrajectory"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("plots skipped"), std::string::npos) << r.out;
  for (const char* f : {"metrics.json", "pose_errors.csv", "rpe_errors.csv", "report.md",
                        "report.html", "config.yaml"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "out" / f)) << f;
  }
  EXPECT_NE(Read(dir / "out/config.yaml").find("rpe_deltas: [1, 5]"), std::string::npos);
}

TEST(EvalCli, KittiMonoSim3AndConfigFile) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3/kitti_07_first160_mono");
  test::TempDir dir;
  test::WriteText(dir / "eval.yaml",
                  "eval:\n  align: sim3\n  rpe_unit: metres\n  rpe_deltas: [10]\n");
  const std::string args =
      "eval --ref " + Shared("kitti/07_first160/poses_07_first160_from_egusa.txt") +
      " --ref-kitti-times " + Shared("kitti/07_first160/times.txt") + " --est " +
      Shared("baselines/orbslam3/kitti_07_first160_mono/KeyFrameTrajectory.txt");
  CliResult r = RunCli(args + " --config " + (dir / "eval.yaml").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("ATE trans rmse [m]             0.3248"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("scale                          8.6755"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RPE 10 metres"), std::string::npos) << r.out;
  test::WriteText(dir / "bad.yaml", "eval:\n  align: sim3\n  allign: se3\n");
  r = RunCli(args + " --config " + (dir / "bad.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("bad.yaml:3: unknown option 'allign'"), std::string::npos) << r.out;
}

TEST(EvalCli, CompareOnEurocGroundTruths) {
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V2_01_easy.txt");
  test::TempDir dir;
  // System "copy": the ground truth itself for V2_01 (runs 1, 2), nothing for MH_01.
  std::filesystem::create_directories(dir / "copy");
  std::filesystem::copy_file(Shared("euroc/groundtruth/V2_01_easy.txt"),
                             dir / "copy/V2_01_easy_1.txt");
  std::filesystem::copy_file(Shared("euroc/groundtruth/V2_01_easy.txt"),
                             dir / "copy/V2_01_easy_2.txt");
  const CliResult r =
      RunCli("compare --ref-dir " + Shared("euroc/groundtruth") +
             " --sequences V2_01_easy,MH_01_easy --runs 2 --system 'copy=" +
             (dir / "copy/{seq}_{run}.txt").string() + "' --out " + (dir / "out").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("| V2_01_easy | **0.0000 (Δ 0.0000)** |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| MH_01_easy | missing |"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("2 runs without a value"), std::string::npos) << r.out;
  for (const char* f : {"table.md", "table.csv", "table.tex", "table.html", "summary.csv"}) {
    EXPECT_TRUE(std::filesystem::is_regular_file(dir / "out" / f)) << f;
  }
  const CliResult bad = RunCli("compare --ref-dir " + Shared("euroc/groundtruth") +
                            " --sequences nosuch --system a=b");
  EXPECT_EQ(bad.code, 2);
  EXPECT_EQ(Lines(bad.out), 1u) << bad.out;
}

}  // namespace
}  // namespace inspectmap
