// Bags on the command line: `info` on each format, `eval` between two bag topics (and a
// bag against a file), ORB-SLAM3's repeated stamps through `eval`, `import` of the real
// MCAP and of a copy cut short (exit 1, OUT.partial), and the one-line errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli_runner.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::RunCli;
using test::Shared;
using test::TempDir;

bool Has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(BagCli, InfoEvalAndImport) {
  IM_REQUIRE_SHARED_DATA("rosbag/nav2_turtlebot.mcap");
  const std::string ros1 = Shared("rosbag/ROS_example.bag");
  auto r = RunCli("info " + ros1);
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "ros1 bag, 3 topics, 26566 messages")) << r.out;
  r = RunCli("info " + Shared("rosbag/tf_example"));
  EXPECT_TRUE(Has(r.out, "ros2-sqlite3 bag, 2 topics, 518 messages")) << r.out;
  r = RunCli("eval --ref " + ros1 + ":/groundtruth --est " + ros1 + ":/ORB-SLAM --align sim3 --no-plots");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "5139 of 8362")) << r.out;
  EXPECT_TRUE(Has(r.out, "ATE trans rmse [m]             5.4145")) << r.out;
  const std::string mcap = Shared("rosbag/nav2_turtlebot.mcap");
  r = RunCli("eval --ref " + mcap + ":/tf:map.base_link --est " + mcap + ":/amcl_pose --align none");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "134 of 135")) << r.out;
  // Unknown topic: one line with the topics that have poses.
  r = RunCli("eval --ref " + mcap + ":/nope --est " + mcap + ":/odom");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(Has(r.out, "no topic /nope; topics with poses: /odom (nav_msgs/Odometry, 2639)")) << r.out;
  EXPECT_EQ(test::Lines(r.out), 1u) << r.out;

  TempDir dir;
  r = RunCli("import --bag " + mcap + " --out " + (dir / "run").string() + " --gt-topic /amcl_pose --quiet");
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "mav0/odom0 <- /odom (nav_msgs/Odometry): 2639 of 2639")) << r.out;
  EXPECT_TRUE(Has(r.out, "skipped: /tf (tf2_msgs/TFMessage)")) << r.out;  // unknown to import: listed
  EXPECT_TRUE(fs::exists(dir / "run/import.json"));
  // The output exists: refused.
  r = RunCli("import --bag " + mcap + " --out " + (dir / "run").string() + " --quiet");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(Has(r.out, "the output exists")) << r.out;
  // Cut short: the complete chunks, exit 1, in OUT.partial only.
  {
    std::ifstream in(mcap, std::ios::binary);
    const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(dir / "cut.mcap", std::ios::binary) << all.substr(0, all.size() * 9 / 10);
  }
  r = RunCli("import --bag " + (dir / "cut.mcap").string() + " --out " + (dir / "cut").string() + " --quiet");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_TRUE(Has(r.out, "partly imported")) << r.out;
  EXPECT_TRUE(Has(r.out, "the readable part is in " + (dir / "cut.partial").string())) << r.out;
  EXPECT_FALSE(fs::exists(dir / "cut"));
}

TEST(BagCli, OrbSlam3RepeatedStampsAreDroppedWithAWarning) {
  IM_REQUIRE_SHARED_DATA("baselines/orbslam3/sim_corridor_robot_mono/f_corr.txt");
  const auto r = RunCli("info " + Shared("baselines/orbslam3/sim_corridor_robot_mono/f_corr.txt"));
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "1510 poses")) << r.out;
  EXPECT_TRUE(Has(r.out, "warning: ")) << r.out;
  EXPECT_TRUE(Has(r.out, "lines 1511-1549 repeat the stamp 1600000207.867706368 s of line 1510: 39 poses "
                         "dropped")) << r.out;
}

}  // namespace
}  // namespace inspectmap
