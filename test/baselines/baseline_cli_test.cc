// Runs `inspectmap baseline opencv-rgbd` end to end on the real fr1/desk slice: exit
// codes, one-line errors, the run folder, re-running from its config.yaml, eval on it.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_runner.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::ReadText;
using test::RunCli;
using test::Shared;

const char kDesk[] = "tum/rgbd_dataset_freiburg1_desk";

TEST(BaselineCli, HelpAndUsageErrors) {
  EXPECT_NE(RunCli("help").out.find("baseline"), std::string::npos);
  EXPECT_EQ(RunCli("baseline --help").code, 0);
  EXPECT_EQ(RunCli("baseline opencv-rgbd --help").code, 0);
  EXPECT_EQ(RunCli("baseline").code, 2);
  EXPECT_EQ(RunCli("baseline opencv-rgbd --out /tmp/x").code, 2);  // no --dataset
}

TEST(BaselineCli, BadInputIsOneLineAndExitTwo) {
  test::TempDir dir;
  auto r = RunCli("baseline opencv-rgbd --dataset " + (dir / "absent").string() + " --out " +
                  (dir / "run").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  EXPECT_FALSE(fs::exists(dir / "run"));
  IM_REQUIRE_SHARED_DATA(kDesk);
  r = RunCli("baseline opencv-rgbd --dataset " + Shared(kDesk) + " --method dvo --out " +
             (dir / "run").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;
  EXPECT_NE(r.out.find("option 'method'"), std::string::npos) << r.out;
  test::WriteText(dir / "bad.yaml", "opencv_rgbd:\n  method: icp\n  max_depth: 3\n");
  r = RunCli("baseline opencv-rgbd --dataset " + Shared(kDesk) + " --config " +
             (dir / "bad.yaml").string() + " --out " + (dir / "run").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("bad.yaml:3: unknown option 'opencv_rgbd.max_depth'"), std::string::npos)
      << r.out;
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(BaselineCli, RunsWritesAndReproducesFromItsConfig) {
  IM_REQUIRE_SHARED_DATA(kDesk);
  test::TempDir dir;
  const std::string run = (dir / "run").string();
  auto r = RunCli("baseline opencv-rgbd --dataset " + Shared(kDesk) + " --method icp --out " + run);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("9 pairs, 9 with a pose, 0 lost"), std::string::npos) << r.out;
  for (const char* f : {"trajectory.txt", "timing.csv", "config.yaml", "summary.json"})
    EXPECT_TRUE(fs::is_regular_file(dir / "run" / f)) << f;
  const std::string traj = ReadText(dir / "run/trajectory.txt");
  EXPECT_EQ(test::Lines(traj), 10u);  // header + 9 poses
  EXPECT_NE(ReadText(dir / "run/config.yaml").find("method: \"icp\""), std::string::npos);
  EXPECT_NE(ReadText(dir / "run/summary.json").find("\"ate_rmse_m\""), std::string::npos);
  // An existing run folder is not overwritten without --force.
  r = RunCli("baseline opencv-rgbd --dataset " + Shared(kDesk) + " --out " + run);
  EXPECT_EQ(r.code, 2) << r.out;
  // The run's config.yaml reproduces it exactly.
  const std::string again = (dir / "again").string();
  r = RunCli("baseline opencv-rgbd --dataset " + Shared(kDesk) + " --config " + run +
             "/config.yaml --out " + again);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_EQ(ReadText(dir / "again/trajectory.txt"), traj);
  // inspectmap eval reads the trajectory against the ground truth.
  r = RunCli("eval --ref " + Shared(kDesk) + "/groundtruth.txt --est " + run + "/trajectory.txt");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("matched poses                  9 of 9"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace inspectmap
