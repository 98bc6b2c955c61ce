// inspectmap import --bag FILE --out RUN: a ROS 1 / ROS 2 / MCAP bag into the
// inspection-run layout (lib/bag/bag_import.h).
#include <CLI/CLI.hpp>
#include <iostream>

#include "bag/bag_import.h"
#include "cli_util.h"
#include "commands.h"

namespace inspectmap::tools {

int RunImport(int argc, char** argv) {
  CLI::App app(
      "Import a recorded bag (ROS 1 .bag, ROS 2 .db3 or its folder, MCAP) into an inspection "
      "run folder (EuRoC layout + wheels and depth): images, depth, IMU, wheel speeds, "
      "odometry and ground-truth poses, sensor.yaml from CameraInfo and /tf_static. Topics "
      "are chosen by message type unless named (\"-\" = none).",
      "inspectmap import");
  std::string bag, out;
  BagImportOptions o;
  bool quiet = false;
  app.add_option("--bag", bag, "the bag file or rosbag2 folder")->required();
  app.add_option("--out", out, "the run folder to write (written as OUT.partial, then renamed)")
      ->required();
  app.add_option("--image-topic", o.image_topic, "sensor_msgs/Image or CompressedImage for cam0");
  app.add_option("--image1-topic", o.image1_topic, "the second camera (cam1), if any");
  app.add_option("--depth-topic", o.depth_topic, "depth images registered to cam0 (depth0)");
  app.add_option("--imu-topic", o.imu_topic, "sensor_msgs/Imu (imu0)");
  app.add_option("--camera-info-topic", o.camera_info_topic, "sensor_msgs/CameraInfo of cam0");
  app.add_option("--camera1-info-topic", o.camera1_info_topic, "sensor_msgs/CameraInfo of cam1");
  app.add_option("--odom-topic", o.odom_topic, "nav_msgs/Odometry (odom0; wheel speeds from its twist)");
  app.add_option("--joint-topic", o.joint_topic, "sensor_msgs/JointState with the wheel joints");
  app.add_option("--gt-topic", o.gt_topic, "a pose topic for state_groundtruth_estimate0");
  app.add_option("--left-joint", o.left_joint, "left wheel joint name (default: contains 'left')");
  app.add_option("--right-joint", o.right_joint, "right wheel joint name (default: contains 'right')");
  app.add_option("--wheel-radius", o.wheel_radius_m, "wheel radius [m], with --wheel-baseline: write wheel0");
  app.add_option("--wheel-baseline", o.wheel_baseline_m, "distance between the wheels [m]");
  app.add_option("--body-frame", o.body_frame, "body frame for T_BS (default: the IMU's frame, else base_link)");
  app.add_option("--depth-factor", o.depth_factor, "16-bit depth units per metre")->capture_default_str();
  app.add_option("--png-compression", o.png_compression, "PNG compression level 0..9")->capture_default_str();
  app.add_flag("--overwrite", o.overwrite, "replace an existing OUT");
  app.add_flag("--quiet", quiet, "no progress line");
  if (int code = ParseCli(app, argc, argv); code >= 0) return code;
  Progress progress("import", quiet, 10.0);
  const BagImportReport report =
      ImportBag(bag, out, o, [&](int64_t done, int64_t total) { progress.Update(done, total); });
  progress.Finish();
  std::cout << FormatImportReport(report);
  if (report.truncated) {
    std::cerr << "error: " << report.read.truncation << "; the readable part is in "
              << report.output.string() << "\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace inspectmap::tools
