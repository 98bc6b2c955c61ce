// Runs the real `inspectmap` binary and checks exit codes and what it prints.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include "cli_runner.h"

namespace inspectmap {
namespace {

using test::CliResult;
using test::Lines;
using test::RunCli;
using test::Shared;

TEST(Cli, HelpListsCommands) {
  const CliResult r = RunCli("help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("info"), std::string::npos);
  EXPECT_EQ(RunCli("info --help").code, 0);
}

TEST(Cli, UnknownCommandAndMissingArgumentAreUsageErrors) {
  EXPECT_EQ(RunCli("frobnicate").code, 2);
  EXPECT_EQ(RunCli("").code, 2);
  EXPECT_EQ(RunCli("info").code, 2);
  EXPECT_EQ(RunCli("info /tmp --no-such-flag").code, 2);
}

TEST(Cli, BadInputIsOneLineAndExitTwo) {
  const CliResult r = RunCli("info /nonexistent/run");
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.out), 1u) << r.out;
  EXPECT_EQ(r.out, "error: /nonexistent/run: data set folder does not exist\n");

  test::TempDir dir;
  test::WriteText(dir / "mav0" / "imu0" / "data.csv", "#t\n1000,0,0,0,0,0,9.8\n900,0,0,0,0,0,9.8\n");
  const CliResult u = RunCli("info " + dir.path().string());
  EXPECT_EQ(u.code, 2);
  EXPECT_EQ(Lines(u.out), 1u) << u.out;
  EXPECT_NE(u.out.find("imu0/data.csv:3: timestamps not sorted"), std::string::npos) << u.out;
}

// --threads and --prefetch before the command: a bad count is one line and exit 2; both
// may be given, in either order.
TEST(Cli, ProcessWideSettingsAreCheckedCounts) {
  for (const char* bad : {"--prefetch -1 help", "--prefetch 65 help", "--prefetch x help", "--threads 0 help"}) {
    const CliResult r = RunCli(bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_EQ(Lines(r.out), 1u) << r.out;
    EXPECT_NE(r.out.find("is not a count from"), std::string::npos) << r.out;
  }
  EXPECT_EQ(RunCli("--prefetch 0 --threads 1 help").code, 0);
  EXPECT_EQ(RunCli("--threads 2 --prefetch 8 help").code, 0);
}

TEST(Cli, BadConfigKeyNamesFileAndLine) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  test::TempDir dir;
  test::WriteText(dir / "c.yaml", "dataset:\n  rgbd_max_gap_s: 0.03\n  max_gapp: 1\n");
  const CliResult r =
      RunCli("info " + Shared("tum/rgbd_dataset_freiburg1_xyz") + " --config " + (dir / "c.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("c.yaml:3: unknown option 'max_gapp'"), std::string::npos) << r.out;
}

TEST(Cli, InfoSummarisesTumSlice) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  test::TempDir dir;
  const CliResult r = RunCli("info " + Shared("tum/rgbd_dataset_freiburg1_xyz") + " --json " +
                       (dir / "info.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("type       tum"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("RGB-D pairs 32"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3000 poses"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(dir / "info.json"));
}

TEST(Cli, InfoSummarisesEurocSliceWithMissingImages) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const CliResult r = RunCli("info " + Shared("euroc/V1_01_easy_first95") + " --ground-truth " +
                       Shared("euroc/groundtruth/V1_01_easy.txt"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("type       euroc"), std::string::npos);
  // cam1 lists 99 images, 4 missing; rate 20 Hz; IMU 200 Hz.
  EXPECT_NE(r.out.find("cam1       camera       99        4      20.00"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("imu0       imu       29120        0     200.00"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("(74 frames inside)"), std::string::npos) << r.out;
}

TEST(Cli, InfoSummarisesKittiSlice) {
  IM_REQUIRE_SHARED_DATA("kitti/07_first160");
  const CliResult r = RunCli("info " + Shared("kitti/07_first160") + " --ground-truth " +
                       Shared("kitti/07_first160/poses_07_first160_from_egusa.txt"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("type       kitti"), std::string::npos);
  EXPECT_NE(r.out.find("image_0    camera      160"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("using the first 160 frames"), std::string::npos) << r.out;
}

TEST(Cli, SimulateWritesAReadableRunAndRefusesToOverwrite) {
  test::TempDir dir;
  const std::string scenario = std::string(INSPECTMAP_SOURCE_DIR) + "/configs/sim/corridor_robot.yaml";
  const std::string out = (dir / "run").string();
  const CliResult r = RunCli("simulate --scenario " + scenario + " --duration 0.5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("8 frames x 1 camera(s)"), std::string::npos) << r.out;
  const CliResult info = RunCli("info " + out);
  ASSERT_EQ(info.code, 0) << info.out;
  EXPECT_NE(info.out.find("type       inspection"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("wheel0     wheel"), std::string::npos) << info.out;
  // An existing run is never silently overwritten; --force replaces it.
  const CliResult again = RunCli("simulate --scenario " + scenario + " --duration 0.5 --out " + out);
  EXPECT_EQ(again.code, 2);
  EXPECT_EQ(Lines(again.out), 1u) << again.out;
  EXPECT_NE(again.out.find("output folder exists and is not empty"), std::string::npos);
  EXPECT_EQ(RunCli("simulate --scenario " + scenario + " --duration 0.5 --force --out " + out).code, 0);
  // No temporary folder is left behind.
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1);
  // A bad scenario names its file.
  test::WriteText(dir / "bad.yaml", "world: worlds/corridor.yaml\nformatt: euroc\n");
  const CliResult bad = RunCli("simulate --scenario " + (dir / "bad.yaml").string() + " --out " +
                               (dir / "run2").string());
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.out.find("bad.yaml:2"), std::string::npos) << bad.out;
}

}  // namespace
}  // namespace inspectmap
