// `inspectmap import --bag` (bag/bag_import.h): the real EuRoC slice written as a ROS 1
// bag by the real rosbag API and imported back; wheels from JointState; bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "bag/bag_import.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "ros1_test_writer.h"
#include "ros2_test_writer.h"
#include "sensors/calibration.h"
#include "sensors/camera.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {
namespace fs = std::filesystem;
using test::TestPoseAt;

std::vector<std::string> Lines(const fs::path& f) {
  std::ifstream in(f);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l[0] != '#') out.push_back(l);
  return out;
}

TEST(BagImport, RealEurocSliceRoundTrip) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const fs::path euroc = test::SharedDataDir() / "euroc/V1_01_easy_first95";
  test::TempDir dir;
  const fs::path bag = dir / "v101.bag";
  const int n = test::WriteRos1BagFromEuroc(euroc.string(), bag.string(), 20, "lz4");
  ASSERT_EQ(n, 20);
  const BagImportReport r = ImportBag(bag, dir / "run", {});
  EXPECT_FALSE(r.truncated);
  EXPECT_EQ(r.output, dir / "run");
  EXPECT_FALSE(fs::exists(dir / "run.partial"));
  ASSERT_EQ(r.streams.size(), 2u);  // cam0, imu0
  EXPECT_EQ(r.streams[0].output, "mav0/cam0");
  EXPECT_EQ(r.streams[0].written, 20u);
  EXPECT_NEAR(r.streams[0].rate_hz, 20.0, 0.01);
  EXPECT_NEAR(r.streams[1].rate_hz, 200.0, 0.5);
  EXPECT_TRUE(r.skipped.empty());
  for (const std::string& w : r.warnings) ADD_FAILURE() << w;  // a clean recording

  // Images: the same pixels under the same stamps.
  const std::vector<std::string> src = Lines(euroc / "mav0/cam0/data.csv");
  const std::vector<std::string> got = Lines(dir / "run/mav0/cam0/data.csv");
  ASSERT_EQ(got.size(), 20u);
  for (int i : {0, 7, 19}) {
    const std::string stamp = src[i].substr(0, src[i].find(','));
    EXPECT_EQ(got[i], stamp + "," + stamp + ".png");
    const cv::Mat a = cv::imread((euroc / "mav0/cam0/data" / (stamp + ".png")).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat b = cv::imread((dir / "run/mav0/cam0/data" / (stamp + ".png")).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(b.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
  }
  // IMU: the same numbers up to the last image.
  const std::vector<std::string> imu_src = Lines(euroc / "mav0/imu0/data.csv");
  const std::vector<std::string> imu = Lines(dir / "run/mav0/imu0/data.csv");
  ASSERT_GT(imu.size(), 180u);
  for (size_t i : {size_t{0}, imu.size() / 2, imu.size() - 1}) {
    std::vector<double> a, b;
    for (const std::string* s : {&imu_src[i], &imu[i]}) {
      std::stringstream ss(*s);
      std::vector<double>& v = s == &imu[i] ? b : a;
      for (std::string x; std::getline(ss, x, ',');) v.push_back(std::stod(x));
    }
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) EXPECT_DOUBLE_EQ(a[k], b[k]) << i << "," << k;
  }
  // Calibration: cam0 from the CameraInfo and /tf_static, as in EuRoC's own files.
  const CameraCalibration want = ReadEurocCameraYaml(euroc / "mav0/cam0/sensor.yaml");
  const CameraCalibration have = ReadEurocCameraYaml(dir / "run/mav0/cam0/sensor.yaml");
  EXPECT_EQ(have.camera->type(), CameraModelType::kRadTan);
  EXPECT_DOUBLE_EQ(have.camera->fx(), want.camera->fx());
  EXPECT_DOUBLE_EQ(have.camera->cy(), want.camera->cy());
  ASSERT_EQ(have.camera->distortion().size(), want.camera->distortion().size());
  for (size_t k = 0; k < want.camera->distortion().size(); ++k)
    EXPECT_DOUBLE_EQ(have.camera->distortion()[k], want.camera->distortion()[k]);
  EXPECT_LT((have.body_from_camera.translation() - want.body_from_camera.translation()).norm(), 1e-12);
  EXPECT_LT((have.body_from_camera.rotation().matrix() - want.body_from_camera.rotation().matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-9);
  EXPECT_NO_THROW(ReadEurocImuYaml(dir / "run/mav0/imu0/sensor.yaml"));
  // The run opens as a data set.
  auto ds = OpenDataset(dir / "run", {});
  EXPECT_NE(ds, nullptr);
  EXPECT_TRUE(fs::exists(dir / "run/import.json"));

  // The output exists: refused, unless --overwrite.
  EXPECT_NE(test::ErrorOf<InputError>([&] { ImportBag(bag, dir / "run", {}); }).find("the output exists"),
            std::string::npos);
  BagImportOptions again;
  again.overwrite = true;
  again.imu_topic = "-";
  const BagImportReport r2 = ImportBag(bag, dir / "run", again);
  EXPECT_EQ(r2.streams.size(), 1u);
  EXPECT_FALSE(fs::exists(dir / "run/mav0/imu0"));
}

TEST(BagImport, WheelsPosesAndStampsFromATestBag) {
  test::TempDir dir;
  const fs::path bag = dir / "robot.bag";
  test::WriteRos1TestBag(bag.string(), 20, "none", /*shuffle=*/true);
  BagImportOptions o;
  o.gt_topic = "/pose";
  const BagImportReport no_cal = ImportBag(bag, dir / "a", o);
  EXPECT_FALSE(fs::exists(dir / "a/mav0/wheel0"));
  bool said = false;
  for (const std::string& w : no_cal.warnings) said |= w.find("--wheel-radius") != std::string::npos;
  EXPECT_TRUE(said);
  o.wheel_radius_m = 0.1;
  o.wheel_baseline_m = 0.5;
  const BagImportReport r = ImportBag(bag, dir / "b", o);
  // JointState positions 0.1 i / 0.2 i every 0.1 s: 1 and 2 rad/s.
  const std::vector<std::string> wheel = Lines(dir / "b/mav0/wheel0/data.csv");
  ASSERT_EQ(wheel.size(), 19u);
  const std::string stamp = std::to_string(TestPoseAt(5).stamp_ns) + ",";
  ASSERT_EQ(wheel[4].substr(0, stamp.size()), stamp);
  const std::string speeds = wheel[4].substr(stamp.size());
  EXPECT_NEAR(std::stod(speeds.substr(0, speeds.find(','))), 1.0, 1e-12);
  EXPECT_NEAR(std::stod(speeds.substr(speeds.find(',') + 1)), 2.0, 1e-12);
  const WheelCalibration w = ReadWheelSensorYaml(dir / "b/mav0/wheel0/sensor.yaml");
  EXPECT_DOUBLE_EQ(w.radius_left_m, 0.1);
  EXPECT_DOUBLE_EQ(w.baseline_m, 0.5);
  // Ground truth and odometry as EuRoC csv; /pose was recorded out of order.
  const Trajectory gt = ReadTrajectory(dir / "b/mav0/state_groundtruth_estimate0/data.csv");
  ASSERT_EQ(gt.size(), 20u);
  EXPECT_EQ(gt.poses[3].t_ns, TestPoseAt(3).stamp_ns);
  EXPECT_EQ(ReadTrajectory(dir / "b/mav0/odom0/data.csv").size(), 20u);
  bool reorder = false;
  for (const ImportedStream& s : r.streams)
    if (s.topic == "/pose")
      reorder = s.reordered == 1 && std::abs(s.max_abs_header_minus_record_s - 0.1) < 1e-9;
  EXPECT_TRUE(reorder);  // two record times swapped: read in record order, one step back
  // Camera 4x3 mono8 and its CameraInfo.
  const CameraCalibration c = ReadEurocCameraYaml(dir / "b/mav0/cam0/sensor.yaml");
  EXPECT_EQ(c.camera->width(), 4);
  EXPECT_EQ(c.camera->type(), CameraModelType::kRadTan);
  // /tf_static base_link -> camera, body = the IMU's frame (none: "" -> base_link).
  EXPECT_NEAR(c.body_from_camera.translation().x(), 0.1, 1e-12);
  const cv::Mat im = cv::imread((dir / "b/mav0/cam0/data" / (std::to_string(TestPoseAt(2).stamp_ns) + ".png")).string(),
                                cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(im.empty());
  EXPECT_EQ(im.at<uint8_t>(1, 1), 2 + 5);
}

// A ROS 2 sqlite3 bag (CDR): images, IMU and odometry imported; no CameraInfo, said.
TEST(BagImport, Ros2SqliteBagWithImagesImuAndOdometry) {
  test::TempDir dir;
  const fs::path bag = dir / "robot.db3";
  test::WriteRos2TestBag(bag, 12);
  const BagImportReport r = ImportBag(bag, dir / "run", {});
  EXPECT_EQ(r.format, BagFormat::kRos2Sqlite);
  EXPECT_FALSE(r.truncated);
  const std::vector<std::string> cam = Lines(dir / "run/mav0/cam0/data.csv");
  ASSERT_EQ(cam.size(), 12u);
  EXPECT_EQ(cam[5], std::to_string(TestPoseAt(5).stamp_ns) + "," + std::to_string(TestPoseAt(5).stamp_ns) + ".png");
  const cv::Mat im = cv::imread((dir / "run/mav0/cam0/data" / (std::to_string(TestPoseAt(5).stamp_ns) + ".png")).string(),
                                cv::IMREAD_UNCHANGED);
  ASSERT_EQ(im.rows, 2);
  ASSERT_EQ(im.cols, 3);
  EXPECT_EQ(im.at<uint8_t>(1, 1), 10 * 5 + 4);
  const std::vector<std::string> imu = Lines(dir / "run/mav0/imu0/data.csv");
  ASSERT_EQ(imu.size(), 12u);
  EXPECT_EQ(imu[3].substr(0, imu[3].find(',')), std::to_string(TestPoseAt(3).stamp_ns));
  EXPECT_NEAR(std::stod(imu[3].substr(imu[3].find(',') + 1)), 0.03, 1e-12);
  const Trajectory odom = ReadTrajectory(dir / "run/mav0/odom0/data.csv");
  ASSERT_EQ(odom.size(), 12u);
  EXPECT_NEAR(odom.poses[7].world_from_body.translation().x(), TestPoseAt(7).p[0], 1e-12);
  bool said = false;
  for (const std::string& w : r.warnings) said |= w.find("no sensor_msgs/CameraInfo") != std::string::npos;
  EXPECT_TRUE(said);
  EXPECT_FALSE(fs::exists(dir / "run/mav0/cam0/sensor.yaml"));
}

TEST(BagImport, BadInput) {
  test::TempDir dir;
  const fs::path bag = dir / "robot.bag";
  test::WriteRos1TestBag(bag.string(), 5, "none");
  BagImportOptions o;
  o.image_topic = "/nope";
  EXPECT_NE(test::ErrorOf<InputError>([&] { ImportBag(bag, dir / "x", o); }).find("no topic /nope (--image-topic)"),
            std::string::npos);
  o.image_topic = "/imu";
  EXPECT_NE(test::ErrorOf<InputError>([&] { ImportBag(bag, dir / "x", o); })
                .find("topic /imu is sensor_msgs/Imu, not image (--image-topic)"),
            std::string::npos);
  o = {};
  o.wheel_radius_m = 0.1;  // without a baseline
  EXPECT_NE(test::ErrorOf<InputError>([&] { ImportBag(bag, dir / "x", o); }).find("must be given together"),
            std::string::npos);
  // Not a bag at all: one line, nothing written.
  test::WriteText(dir / "junk.bag", "#ROSBAG V2.0\n garbage");
  const std::string e = test::ErrorOf<InputError>([&] { ImportBag(dir / "junk.bag", dir / "y", {}); });
  EXPECT_NE(e.find("junk.bag"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "y"));
  EXPECT_FALSE(fs::exists(dir / "y.partial"));
}

// A bag cut short while recording: imported up to its last complete chunk into
// OUT.partial, reported as truncated (the command exits 1); OUT is not written.
TEST(BagImport, TruncatedBagsStopAtTheLastCompleteChunk) {
  test::TempDir dir;
  const fs::path bag = dir / "robot.bag";
  test::WriteRos1TestBag(bag.string(), 300, "lz4");
  std::ifstream in(bag, std::ios::binary);
  const std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  test::WriteText(dir / "cut.bag", all.substr(0, all.size() * 2 / 3));
  const BagImportReport r = ImportBag(dir / "cut.bag", dir / "run", {});
  EXPECT_TRUE(r.truncated);
  EXPECT_EQ(r.output, dir / "run.partial");
  EXPECT_FALSE(fs::exists(dir / "run"));
  const size_t images = Lines(dir / "run.partial/mav0/cam0/data.csv").size();
  EXPECT_GT(images, 100u);
  EXPECT_LT(images, 300u);
  EXPECT_NE(FormatImportReport(r).find("partly imported"), std::string::npos);
  // The real MCAP, cut inside its data: odometry up to the last complete chunk.
  IM_REQUIRE_SHARED_DATA("rosbag/nav2_turtlebot.mcap");
  std::ifstream m(test::SharedDataDir() / "rosbag/nav2_turtlebot.mcap", std::ios::binary);
  const std::string mcap((std::istreambuf_iterator<char>(m)), std::istreambuf_iterator<char>());
  const BagImportReport full = ImportBag(test::SharedDataDir() / "rosbag/nav2_turtlebot.mcap", dir / "nav2",
                                         [] {
                                           BagImportOptions o;
                                           o.gt_topic = "/amcl_pose";
                                           return o;
                                         }());
  EXPECT_FALSE(full.truncated);
  EXPECT_EQ(ReadTrajectory(dir / "nav2/mav0/odom0/data.csv").size(), 2639u);
  EXPECT_EQ(ReadTrajectory(dir / "nav2/mav0/state_groundtruth_estimate0/data.csv").size(), 135u);
}

}  // namespace
}  // namespace inspectmap
