// inspectmap track end to end on the real TUM fr1/xyz slice, then eval on its output;
// one-line errors and exit 2 for bad input.
#include <gtest/gtest.h>

#include <filesystem>

#include "support/test_support.h"
#include "tools/cli_runner.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::RunCli;

TEST(TrackCli, TracksTheFr1XyzSliceAndEvalReadsTheResult) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  test::TempDir tmp;
  const std::string ds = test::Shared("tum/rgbd_dataset_freiburg1_xyz");
  const std::string run = (tmp / "run").string();
  const auto r = RunCli("track --quiet --dataset " + ds + " --config " +
                        std::string(INSPECTMAP_SOURCE_DIR) + "/configs/slam/tum_fr1.yaml --out " + run);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("tracked 32 of 32 frames (0 lost"), std::string::npos) << r.out;
  for (const char* f : {"trajectory.txt", "keyframes.txt", "map.bin", "map.ply", "timing.csv",
                        "log.txt", "summary.json", "config.yaml", "manifest.json"})
    EXPECT_TRUE(fs::exists(tmp / "run" / f)) << f;
  // 32 poses + the header line; 33 timing lines.
  EXPECT_EQ(test::Lines(test::ReadText(tmp / "run/timing.csv")), 33u);
  const auto e = RunCli("eval --ref " + ds + "/groundtruth.txt --est " + run + "/trajectory.txt");
  ASSERT_EQ(e.code, 0) << e.out;
  EXPECT_NE(e.out.find("matched poses                  32 of 32"), std::string::npos) << e.out;

  // The run folder exists now: a second run needs --force.
  const auto again = RunCli("track --quiet --dataset " + ds + " --out " + run);
  EXPECT_EQ(again.code, 2) << again.out;
}

TEST(TrackCli, BadInputIsOneLineAndExit2) {
  test::TempDir tmp;
  const auto missing = RunCli("track --dataset " + (tmp / "nope").string() + " --out " + (tmp / "r").string());
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.out.find("nope"), std::string::npos) << missing.out;
  EXPECT_EQ(test::Lines(missing.out), 1u) << missing.out;
  EXPECT_FALSE(fs::exists(tmp / "r"));

  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  const std::string ds = test::Shared("tum/rgbd_dataset_freiburg1_xyz");
  const auto bad_key = RunCli("track --dataset " + ds + " --out " + (tmp / "r").string() +
                              " --set tracking.no_such_key=3");
  EXPECT_EQ(bad_key.code, 2);
  EXPECT_NE(bad_key.out.find("unknown option 'tracking.no_such_key'"), std::string::npos) << bad_key.out;
  const auto bad_value = RunCli("track --dataset " + ds + " --out " + (tmp / "r").string() +
                                " --set depth.sigma_inv_depth=-1");
  EXPECT_EQ(bad_value.code, 2);
  EXPECT_NE(bad_value.out.find("depth.sigma_inv_depth"), std::string::npos) << bad_value.out;
  // --rgbd-max-gap is honoured: fr1's depth is 12-17 ms off the colour stamps, so a
  // 5 ms gap leaves no pair.
  const auto no_pairs = RunCli("track --dataset " + ds + " --out " + (tmp / "r").string() +
                               " --rgbd-max-gap 0.005");
  EXPECT_EQ(no_pairs.code, 2) << no_pairs.out;
  EXPECT_NE(no_pairs.out.find("no colour/depth pairs"), std::string::npos) << no_pairs.out;
  // An EuRoC run has no depth: asked for RGB-D, a clear error, no run folder.
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const auto no_depth = RunCli("track --system rgbd --dataset " + test::Shared("euroc/V1_01_easy_first95") +
                               " --out " + (tmp / "r").string());
  EXPECT_EQ(no_depth.code, 2) << no_depth.out;
  EXPECT_NE(no_depth.out.find("no depth stream"), std::string::npos) << no_depth.out;
  EXPECT_FALSE(fs::exists(tmp / "r"));
  // An unknown system is one line naming the option.
  const auto bad_system = RunCli("track --system lidar --dataset " + ds + " --out " + (tmp / "r").string());
  EXPECT_EQ(bad_system.code, 2) << bad_system.out;
  EXPECT_NE(bad_system.out.find("unknown system 'lidar'"), std::string::npos) << bad_system.out;
  // A monocular sequence that never moves is not initialised: exit 1, reported.
  const auto still = RunCli("track --system mono --max-frames 30 --dataset " +
                            test::Shared("euroc/V1_01_easy_first95") + " --out " + (tmp / "m").string());
  EXPECT_EQ(still.code, 1) << still.out;
  EXPECT_NE(still.out.find("not initialised"), std::string::npos) << still.out;
}

// The VIO on the real V1_01 slice (the MAV stands still): exit 0, the VIO's files; a
// data set without an IMU is one line and exit 2.
TEST(TrackCli, VioOnTheRealV101SliceAndNoImuIsExit2) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  test::TempDir tmp;
  const std::string ds = test::Shared("euroc/V1_01_easy_first95");
  const auto r = RunCli("track --quiet --system vio --dataset " + ds + " --config " +
                        std::string(INSPECTMAP_SOURCE_DIR) + "/configs/vio/euroc.yaml --out " + (tmp / "v").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("initialised still"), std::string::npos) << r.out;
  for (const char* f : {"trajectory.txt", "keyframes.txt", "states.csv", "map.bin", "map.ply", "timing.csv",
                        "log.txt", "summary.json", "config.yaml", "manifest.json"})
    EXPECT_TRUE(fs::exists(tmp / "v" / f)) << f;
  EXPECT_NE(test::ReadText(tmp / "v/config.yaml").find("window_size: 10"), std::string::npos);
  EXPECT_NE(test::ReadText(tmp / "v/config.yaml").find("tracking: \"semi_direct\""), std::string::npos);
  // The faster semi-direct preset reads and is recorded in the effective config.
  const auto fast = RunCli("track --quiet --system vio --dataset " + ds + " --config " +
                           std::string(INSPECTMAP_SOURCE_DIR) + "/configs/vio/euroc_fast.yaml --max-frames 20 --out " +
                           (tmp / "f").string());
  ASSERT_EQ(fast.code, 0) << fast.out;
  EXPECT_NE(test::ReadText(tmp / "f/config.yaml").find("levels_without_depth: 2"), std::string::npos);
  // Stereo + IMU (the slice has cam1): the preset reads, summary.json has the matches.
  const auto st = RunCli("track --quiet --system vio --dataset " + ds + " --config " +
                         std::string(INSPECTMAP_SOURCE_DIR) + "/configs/vio/euroc_stereo.yaml --max-frames 30 --out " +
                         (tmp / "s").string());
  ASSERT_EQ(st.code, 0) << st.out;
  EXPECT_NE(test::ReadText(tmp / "s/config.yaml").find("stereo: true"), std::string::npos);
  EXPECT_NE(test::ReadText(tmp / "s/summary.json").find("\"matches_per_frame_mean\""), std::string::npos);
  // A KITTI sequence has no IMU.
  IM_REQUIRE_SHARED_DATA("kitti/07_first160");
  const auto no_imu = RunCli("track --system vio --dataset " + test::Shared("kitti/07_first160") + " --out " +
                             (tmp / "k").string());
  EXPECT_EQ(no_imu.code, 2) << no_imu.out;
  EXPECT_NE(no_imu.out.find("no IMU"), std::string::npos) << no_imu.out;
  // One error line (the reader's warning about the slice's times.txt may precede it).
  EXPECT_EQ(no_imu.out.find("error:"), no_imu.out.rfind("error:")) << no_imu.out;
  EXPECT_FALSE(fs::exists(tmp / "k"));
}

// The visual-wheel system on a data set without wheels runs visual only (logged, exit 0);
// unknown wheel systems and a wheel baseline without wheels are one line and exit 2.
TEST(TrackCli, WheelSystemWithoutWheelsAndBadWheelInput) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  test::TempDir tmp;
  const std::string ds = test::Shared("tum/rgbd_dataset_freiburg1_xyz");
  const auto r = RunCli("track --quiet --system wheel-rgbd --dataset " + ds + " --config " +
                        std::string(INSPECTMAP_SOURCE_DIR) + "/configs/slam/tum_fr1.yaml --out " + (tmp / "w").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("wheel-rgbd: tracked 32 of 32"), std::string::npos) << r.out;
  EXPECT_NE(test::ReadText(tmp / "w/log.txt").find("no wheel stream (wheel0/): the run is visual only"),
            std::string::npos);
  const std::string summary = test::ReadText(tmp / "w/summary.json");
  EXPECT_NE(summary.find("\"system\": \"wheel-rgbd\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"used\": false"), std::string::npos) << summary;
  const auto bad = RunCli("track --system wheel-lidar --dataset " + ds + " --out " + (tmp / "b").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("unknown system 'lidar'"), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(tmp / "b"));
  const auto odo = RunCli("baseline wheel-odometry --dataset " + ds + " --out " + (tmp / "o").string());
  EXPECT_EQ(odo.code, 2) << odo.out;
  EXPECT_NE(odo.out.find("no wheel stream"), std::string::npos) << odo.out;
  EXPECT_EQ(odo.out.find("error:"), odo.out.rfind("error:")) << odo.out;
  EXPECT_FALSE(fs::exists(tmp / "o"));
}

}  // namespace
}  // namespace inspectmap
