// `inspectmap import --bag`: a recorded bag (ROS 1, ROS 2 .db3, MCAP) into the
// inspection-run layout (docs/formats.md), so every command reads it like a EuRoC or
// simulated run:
//
//   mav0/cam0/ (cam1/)  data.csv, data/<header stamp ns>.png|.jpg, sensor.yaml from
//                       the sensor_msgs/CameraInfo (T_BS from /tf_static when the
//                       body -> camera frames are linked, else identity, said)
//   mav0/depth0/        16-bit PNG depth (32FC1 metres scaled by depth_factor)
//   mav0/imu0/          data.csv (header stamps, gyro, accel), sensor.yaml (the rate
//                       measured; the noise figures are not in a bag: placeholders,
//                       said in its comment)
//   mav0/wheel0/        wheel angular speeds from sensor_msgs/JointState (velocity, or
//                       differentiated positions) or from nav_msgs/Odometry's twist and
//                       the given radius / baseline; only with --wheel-radius and
//                       --wheel-baseline (the calibration a bag does not hold)
//   mav0/odom0/data.csv the Odometry poses (EuRoC csv), for comparison
//   mav0/state_groundtruth_estimate0/data.csv   from --gt-topic (any pose topic)
//   import.json         what was read: topics, counts, rates, gaps, reordering, header
//                       vs record time, skipped topics, warnings, MB/s
//
// Topics are chosen by message type when not named: the image topic (one Image or
// CompressedImage topic, or the one named like left / cam0 / color / image_raw
// among several; else an error listing them), depth (an Image topic named like
// depth), the IMU, the CameraInfo in the image topic's namespace. Other topics are
// listed as skipped. Stamps: the header stamp (rows sorted by it; the number of
// reordered messages reported), gaps longer than gap_factor x the median period
// counted, the header - record time offset reported (warned above 0.1 s).
//
// The run is written into OUT.partial and renamed to OUT when complete. A bag cut
// short is imported up to its last complete record and left in OUT.partial:
// BagImportReport::truncated, and the command exits 1.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "bag/bag_reader.h"
#include "util/progress.h"

namespace inspectmap {

struct BagImportOptions {
  // Topics; "" = chosen by type (above), "-" = none.
  std::string image_topic, image1_topic, depth_topic, imu_topic, camera_info_topic,
      camera1_info_topic, odom_topic, joint_topic, gt_topic;
  // JointState names of the wheels; "" = the names containing "left" / "right".
  std::string left_joint, right_joint;
  double wheel_radius_m = 0;    // [m], > 0 to write wheel0
  double wheel_baseline_m = 0;  // [m], > 0 to write wheel0
  std::string body_frame;       // "" = the IMU's frame, else base_link
  double depth_factor = 5000;   // 16-bit units per metre for depth0 (32FC1 is scaled)
  int png_compression = 1;      // cv::IMWRITE_PNG_COMPRESSION, 0..9
  double gap_factor = 3.0;      // a stamp step > gap_factor x median period is a gap
  double header_record_warn_s = 0.1;  // |header - record| above this: a warning [s]
  bool overwrite = false;       // replace an existing OUT
  // Throws InputError naming the bad option.
  void Check() const;
};

struct ImportedStream {
  std::string topic, type;
  std::string output;  // "mav0/cam0", ... or "skipped (unknown type)"
  size_t messages = 0, written = 0;
  size_t reordered = 0;   // messages whose header stamp is before the previous one
  size_t duplicates = 0;  // repeated header stamps (the first kept)
  size_t gaps = 0;
  double max_gap_s = 0, rate_hz = 0;
  double median_header_minus_record_s = 0, max_abs_header_minus_record_s = 0;
};

struct BagImportReport {
  std::filesystem::path output;  // OUT, or OUT.partial when truncated
  BagFormat format = BagFormat::kRos1;
  std::vector<ImportedStream> streams;
  std::vector<std::string> skipped;  // "topic (type)": not imported
  std::vector<std::string> warnings;
  BagReadStats read;
  double seconds = 0, mb_per_s = 0;
  bool truncated = false;
};

// Throws InputError for a bag that cannot be read, missing or ambiguous topics, an
// unsupported image encoding, or an existing OUT (unless overwrite).
BagImportReport ImportBag(const std::filesystem::path& bag, const std::filesystem::path& out,
                          const BagImportOptions& options, const ProgressFn& progress = {});

// One paragraph for the terminal.
std::string FormatImportReport(const BagImportReport& report);

}  // namespace inspectmap
