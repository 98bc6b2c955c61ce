// Data set readers on the real shared slices (../shared/data) and on small
// synthetic layouts for every bad-input case.
#include "io/dataset.h"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "io/dataset_summary.h"
#include "io/image_io.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::SharedDataDir;

const char* kFr1Xyz = "tum/rgbd_dataset_freiburg1_xyz";
const char* kFr1Desk = "tum/rgbd_dataset_freiburg1_desk";
const char* kEurocV101 = "euroc/V1_01_easy_first95";
const char* kKitti07 = "kitti/07_first160";

TEST(TumDataset, ReadsFr1XyzSlice) {
  IM_REQUIRE_SHARED_DATA(kFr1Xyz);
  const fs::path root = SharedDataDir() / kFr1Xyz;
  EXPECT_EQ(DetectDatasetType(root), DatasetType::kTum);
  auto d = OpenDataset(root);
  ASSERT_EQ(d->cameras().size(), 1u);
  const ImageStream& rgb = d->cameras()[0];
  EXPECT_EQ(rgb.records.size(), 37u);
  EXPECT_EQ(rgb.MissingCount(), 0u);
  EXPECT_EQ(rgb.records.front().t_ns, 1305031102175304000);
  EXPECT_EQ(rgb.records.back().t_ns, 1305031103375327000);
  ASSERT_TRUE(d->depth());
  EXPECT_EQ(d->depth()->records.size(), 37u);
  EXPECT_EQ(d->depth()->records.front().t_ns, 1305031102160407000);
  // fr1 preset: 640x480 radtan with the TUM calibration.
  ASSERT_EQ(d->rig().cameras.size(), 1u);
  const CameraModel& cam = *d->rig().cameras[0].camera;
  EXPECT_EQ(cam.width(), 640);
  EXPECT_EQ(cam.height(), 480);
  EXPECT_DOUBLE_EQ(cam.fx(), 517.3);
  EXPECT_DOUBLE_EQ(cam.cy(), 255.3);
  ASSERT_TRUE(d->rig().depth);
  EXPECT_DOUBLE_EQ(d->rig().depth->depth_factor, 5000.0);
  // Ground truth: the full 30 s file.
  ASSERT_TRUE(d->ground_truth());
  EXPECT_EQ(d->ground_truth()->size(), 3000u);
  EXPECT_EQ(d->ground_truth()->poses.front().t_ns, 1305031098665900000);
  EXPECT_NEAR(d->ground_truth()->poses.front().world_from_body.translation().x(), 1.3563, 1e-12);
  EXPECT_EQ(d->ground_truth()->poses.back().t_ns, 1305031128755500000);
}

TEST(TumDataset, AssociatesColourAndDepthLikeAssociatePy) {
  IM_REQUIRE_SHARED_DATA(kFr1Xyz);
  auto d = OpenDataset(SharedDataDir() / kFr1Xyz);
  const auto pairs = d->AssociateRgbd(0.02);
  // TUM associate.py (max difference 0.02 s) pairs 32 of the 37 frames, the count
  // ORB-SLAM3 tracked on this slice (baselines/orbslam3: 32 poses).
  ASSERT_EQ(pairs.size(), 32u);
  // First pair: rgb 1305031102.175304 with depth 1305031102.160407 (14.9 ms).
  EXPECT_EQ(pairs[0].color_index, 0u);
  EXPECT_EQ(pairs[0].depth_index, 0u);
  EXPECT_EQ(pairs[0].gap_ns, 14897000);
  for (const auto& p : pairs) EXPECT_LE(p.gap_ns, 20'000'000);
  // A tight gap drops pairs.
  EXPECT_LT(d->AssociateRgbd(0.005).size(), pairs.size());
}

TEST(TumDataset, LoadsImagesOnDemand) {
  IM_REQUIRE_SHARED_DATA(kFr1Xyz);
  auto d = OpenDataset(SharedDataDir() / kFr1Xyz);
  cv::Mat gray = LoadImage(d->cameras()[0].records[0].path, ImageLoadMode::kGray);
  EXPECT_EQ(gray.cols, 640);
  EXPECT_EQ(gray.rows, 480);
  cv::Mat depth = LoadDepthMetres(d->depth()->records[0].path, 5000.0);
  EXPECT_EQ(depth.type(), CV_32F);
  double mn, mx;
  cv::minMaxLoc(depth, &mn, &mx);
  EXPECT_GE(mn, 0.0);
  EXPECT_GT(mx, 0.5);  // a desk scene: depths of about 0.5..3 m
  EXPECT_LT(mx, 13.2);
}

TEST(TumDataset, ReadsFr1DeskSlice) {
  IM_REQUIRE_SHARED_DATA(kFr1Desk);
  auto d = OpenDataset(SharedDataDir() / kFr1Desk);
  EXPECT_EQ(d->cameras()[0].records.size(), 9u);
  EXPECT_EQ(d->cameras()[0].records.front().t_ns, 1305031453359684000);
  EXPECT_EQ(d->depth()->records.front().t_ns, 1305031453374112000);
  ASSERT_TRUE(d->ground_truth());
  EXPECT_EQ(d->ground_truth()->size(), 2335u);
}

TEST(EurocDataset, ReadsV101Slice) {
  IM_REQUIRE_SHARED_DATA(kEurocV101);
  const fs::path root = SharedDataDir() / kEurocV101;
  EXPECT_EQ(DetectDatasetType(root), DatasetType::kEuroc);
  auto d = OpenDataset(root);
  ASSERT_EQ(d->cameras().size(), 2u);
  EXPECT_EQ(d->cameras()[0].name, "cam0");
  EXPECT_EQ(d->cameras()[0].records.size(), 95u);
  EXPECT_EQ(d->cameras()[0].MissingCount(), 0u);
  EXPECT_EQ(d->cameras()[0].records.front().t_ns, 1403715273262142976);
  EXPECT_EQ(d->cameras()[0].records.back().t_ns, 1403715277962142976);
  // cam1 lists 99 rows, 4 of whose PNGs are absent.
  EXPECT_EQ(d->cameras()[1].records.size(), 99u);
  EXPECT_EQ(d->cameras()[1].MissingCount(), 4u);
  EXPECT_FALSE(d->warnings().empty());
  // The full IMU stream: 145.6 s at 200 Hz.
  EXPECT_EQ(d->imu().size(), 29120u);
  EXPECT_EQ(d->imu().front().t_ns, 1403715273262142976);
  EXPECT_NEAR(d->imu().front().accel_m_s2.x(), 9.0874956666666655, 1e-15);
  EXPECT_EQ(d->imu().back().t_ns, 1403715418857143040);
  ASSERT_TRUE(d->rig().imu);
  EXPECT_DOUBLE_EQ(d->rig().imu->noise.gyro_noise_density, 1.6968e-04);
  EXPECT_DOUBLE_EQ(d->rig().cameras[0].camera->fx(), 458.654);
  EXPECT_NEAR(d->rig().cameras[0].body_from_camera.translation().x(), -0.0216401454975, 1e-12);
  EXPECT_FALSE(d->ground_truth());  // the csv is not part of the slice
}

TEST(EurocDataset, GroundTruthFromOption) {
  IM_REQUIRE_SHARED_DATA(kEurocV101);
  DatasetOptions o;
  o.ground_truth = (SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
  auto d = OpenDataset(SharedDataDir() / kEurocV101, o);
  ASSERT_TRUE(d->ground_truth());
  const DatasetSummary s = Summarize(*d);
  // The ground truth starts at 1403715274.302 s, 1.04 s after the first image.
  EXPECT_EQ(s.frames_with_ground_truth, 74u);
  EXPECT_NEAR(s.ground_truth_coverage, (277.962142976 - 274.30214) / 4.7, 1e-3);
}

TEST(EurocDataset, CursorWalksStreamsInTimeOrder) {
  IM_REQUIRE_SHARED_DATA(kEurocV101);
  auto d = OpenDataset(SharedDataDir() / kEurocV101);
  DatasetCursor cursor(*d);
  Measurement m;
  TimeNs last = 0;
  size_t images = 0, imu = 0;
  while (cursor.Next(&m)) {
    EXPECT_GE(m.t_ns, last);
    last = m.t_ns;
    if (m.kind == Measurement::Kind::kImage) ++images;
    if (m.kind == Measurement::Kind::kImu) ++imu;
  }
  EXPECT_EQ(images, 95u + 95u);  // missing cam1 images are skipped
  EXPECT_EQ(imu, 29120u);
}

TEST(KittiDataset, ReadsSeq07Slice) {
  IM_REQUIRE_SHARED_DATA(kKitti07);
  const fs::path root = SharedDataDir() / kKitti07;
  EXPECT_EQ(DetectDatasetType(root), DatasetType::kKitti);
  DatasetOptions o;
  o.ground_truth = (root / "poses_07_first160_from_egusa.txt").string();
  auto d = OpenDataset(root, o);
  ASSERT_EQ(d->cameras().size(), 1u);
  // times.txt has 1101 stamps, image_0/ the first 160 frames: the tail is cut.
  EXPECT_EQ(d->cameras()[0].records.size(), 160u);
  EXPECT_EQ(d->cameras()[0].records.front().t_ns, 0);
  EXPECT_EQ(d->cameras()[0].records.back().t_ns, 16533760000);
  const CameraModel& cam = *d->rig().cameras[0].camera;
  EXPECT_DOUBLE_EQ(cam.fx(), 707.0912);
  EXPECT_DOUBLE_EQ(cam.cx(), 601.8873);
  EXPECT_EQ(cam.width(), 1226);
  EXPECT_EQ(cam.height(), 370);
  ASSERT_TRUE(d->ground_truth());
  EXPECT_EQ(d->ground_truth()->size(), 160u);
  EXPECT_EQ(d->ground_truth()->poses.back().t_ns, 16533760000);
  const DatasetSummary s = Summarize(*d);
  EXPECT_NEAR(s.ground_truth_coverage, 1.0, 1e-12);
  EXPECT_NEAR(s.ground_truth_length_m, 90.6, 0.1);  // the README's 90.6 m
}

// ---- Synthetic layouts for bad input ---------------------------------------

const char* kCamYaml = R"(%YAML:1.0
sensor_type: camera
T_BS:
  cols: 4
  rows: 4
  data: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]
rate_hz: 20
resolution: [64, 48]
camera_model: pinhole
intrinsics: [50.0, 50.0, 32.0, 24.0]
distortion_model: radial-tangential
distortion_coefficients: [0.0, 0.0, 0.0, 0.0]
)";

void WritePng(const fs::path& path) {
  fs::create_directories(path.parent_path());
  cv::Mat img(48, 64, CV_8UC1, cv::Scalar(128));
  cv::imwrite(path.string(), img);
}

// A tiny valid EuRoC layout with `n` images at 20 Hz and 200 Hz IMU.
fs::path MakeEuroc(const test::TempDir& dir, int n = 3) {
  const fs::path mav0 = dir / "run" / "mav0";
  std::string csv = "#timestamp [ns],filename\n";
  for (int i = 0; i < n; ++i) {
    const std::string t = std::to_string(1000000000LL + i * 50000000LL);
    csv += t + "," + t + ".png\n";
    WritePng(mav0 / "cam0" / "data" / (t + ".png"));
  }
  test::WriteText(mav0 / "cam0" / "data.csv", csv);
  test::WriteText(mav0 / "cam0" / "sensor.yaml", kCamYaml);
  std::string imu = "#timestamp [ns],wx,wy,wz,ax,ay,az\n";
  for (int i = 0; i < 10 * n; ++i)
    imu += std::to_string(1000000000LL + i * 5000000LL) + ",0,0,0,0,0,9.81\n";
  test::WriteText(mav0 / "imu0" / "data.csv", imu);
  return dir / "run";
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no InputError>";
}

// An inspection run: the EuRoC layout plus wheel0/ and depth0/ (docs/formats.md).
fs::path MakeInspection(const test::TempDir& dir) {
  const fs::path root = MakeEuroc(dir, 4);
  const fs::path mav0 = root / "mav0";
  std::string wheel = "#timestamp [ns],left [rad/s],right [rad/s]\n";
  for (int i = 0; i < 20; ++i)
    wheel += std::to_string(1000000000LL + i * 10000000LL) + "," + std::to_string(2.0 + 0.1 * i) +
             ",2.5\n";
  test::WriteText(mav0 / "wheel0" / "data.csv", wheel);
  test::WriteText(mav0 / "wheel0" / "sensor.yaml",
                  "sensor_type: wheel\nrate_hz: 100\nradius_left_m: 0.075\nradius_right_m: 0.076\n"
                  "baseline_m: 0.42\nticks_per_revolution: 0\nspeed_noise_density: 0.02\n");
  std::string depth = "#timestamp [ns],filename\n";
  for (int i = 0; i < 4; ++i) {
    const std::string t = std::to_string(1000000000LL + i * 50000000LL + 1000000LL);
    depth += t + "," + t + ".png\n";
    fs::create_directories(mav0 / "depth0" / "data");
    cv::Mat d(48, 64, CV_16UC1, cv::Scalar(5000 * (i + 1)));  // 1, 2, 3, 4 m
    cv::imwrite((mav0 / "depth0" / "data" / (t + ".png")).string(), d);
  }
  test::WriteText(mav0 / "depth0" / "data.csv", depth);
  test::WriteText(mav0 / "depth0" / "sensor.yaml", "sensor_type: depth\ndepth_factor: 5000\n");
  return root;
}

TEST(InspectionDataset, ReadsWheelAndDepth) {
  test::TempDir dir;
  const fs::path root = MakeInspection(dir);
  EXPECT_EQ(DetectDatasetType(root), DatasetType::kInspection);
  auto d = OpenDataset(root);
  EXPECT_EQ(d->type(), DatasetType::kInspection);
  ASSERT_EQ(d->wheel().size(), 20u);
  EXPECT_EQ(d->wheel()[3].t_ns, 1030000000);
  EXPECT_DOUBLE_EQ(d->wheel()[3].left, 2.3);
  EXPECT_DOUBLE_EQ(d->wheel()[3].right, 2.5);
  ASSERT_TRUE(d->rig().wheel);
  EXPECT_DOUBLE_EQ(d->rig().wheel->radius_right_m, 0.076);
  EXPECT_DOUBLE_EQ(d->rig().wheel->baseline_m, 0.42);
  ASSERT_TRUE(d->depth());
  EXPECT_EQ(d->depth()->records.size(), 4u);
  const auto pairs = d->AssociateRgbd(0.02);
  ASSERT_EQ(pairs.size(), 4u);
  EXPECT_EQ(pairs[2].gap_ns, 1000000);
  cv::Mat m = LoadDepthMetres(d->depth()->records[2].path, d->rig().depth->depth_factor);
  EXPECT_FLOAT_EQ(m.at<float>(10, 10), 3.0f);
  const DatasetSummary s = Summarize(*d);
  ASSERT_EQ(s.streams.size(), 4u);  // cam0, depth0, imu0, wheel0
  EXPECT_EQ(s.streams[3].name, "wheel0");
  EXPECT_NEAR(s.streams[3].rate_hz, 100.0, 1e-9);
}

TEST(InspectionDataset, MissingWheelCalibrationAndBadWheelLine) {
  test::TempDir dir;
  const fs::path root = MakeInspection(dir);
  fs::remove(root / "mav0" / "wheel0" / "sensor.yaml");
  EXPECT_NE(ErrorOf([&] { OpenDataset(root); }).find("missing wheel calibration"),
            std::string::npos);
  test::WriteText(root / "mav0" / "wheel0" / "sensor.yaml",
                  "sensor_type: wheel\nradius_left_m: 0.1\nradius_right_m: 0.1\nbaseline_m: -1\n");
  EXPECT_NE(ErrorOf([&] { OpenDataset(root); }).find("baseline_m"), std::string::npos);
  test::WriteText(root / "mav0" / "wheel0" / "sensor.yaml",
                  "sensor_type: wheel\nradius_left_m: 0.1\nradius_right_m: 0.1\nbaseline_m: 0.5\n"
                  "wheel_base: 3\n");
  EXPECT_NE(ErrorOf([&] { OpenDataset(root); }).find("unknown key 'wheel_base'"),
            std::string::npos);
  test::WriteText(root / "mav0" / "wheel0" / "sensor.yaml",
                  "sensor_type: wheel\nradius_left_m: 0.1\nradius_right_m: 0.1\nbaseline_m: 0.5\n");
  test::WriteText(root / "mav0" / "wheel0" / "data.csv", "#t,l,r\n1000000000,1.0,inf\n");
  const std::string e = ErrorOf([&] { OpenDataset(root); });
  EXPECT_NE(e.find("wheel0/data.csv:2: column 3"), std::string::npos) << e;
}

TEST(DatasetBadInput, SyntheticEurocOpens) {
  test::TempDir dir;
  auto d = OpenDataset(MakeEuroc(dir));
  EXPECT_EQ(d->cameras()[0].records.size(), 3u);
  EXPECT_EQ(d->imu().size(), 30u);
}

TEST(DatasetBadInput, MissingFolder) {
  EXPECT_NE(ErrorOf([] { OpenDataset("/nonexistent/run"); }).find("does not exist"),
            std::string::npos);
}

TEST(DatasetBadInput, UnknownLayout) {
  test::TempDir dir;
  test::WriteText(dir / "readme.txt", "hello");
  EXPECT_NE(ErrorOf([&] { OpenDataset(dir.path()); }).find("not a known data set layout"),
            std::string::npos);
}

TEST(DatasetBadInput, MissingCalibration) {
  test::TempDir dir;
  const fs::path root = MakeEuroc(dir);
  fs::remove(root / "mav0" / "cam0" / "sensor.yaml");
  const std::string e = ErrorOf([&] { OpenDataset(root); });
  EXPECT_NE(e.find("cam0/sensor.yaml: missing calibration of cam0"), std::string::npos) << e;
}

TEST(DatasetBadInput, TumWithoutPresetNeedsCalibration) {
  test::TempDir dir;
  test::WriteText(dir / "rgb.txt", "1.0 rgb/1.png\n");
  test::WriteText(dir / "depth.txt", "1.0 depth/1.png\n");
  const std::string e = ErrorOf([&] { OpenDataset(dir.path()); });
  EXPECT_NE(e.find("missing calibration"), std::string::npos) << e;
}

TEST(DatasetBadInput, UnsortedTimestampsNameFileAndLine) {
  test::TempDir dir;
  const fs::path root = MakeEuroc(dir);
  test::WriteText(root / "mav0" / "cam0" / "data.csv",
                  "#timestamp [ns],filename\n1050000000,1050000000.png\n1000000000,1000000000.png\n");
  const std::string e = ErrorOf([&] { OpenDataset(root); });
  EXPECT_NE(e.find("cam0/data.csv:3: timestamps not sorted"), std::string::npos) << e;
}

TEST(DatasetBadInput, DuplicateTimestamps) {
  test::TempDir dir;
  const fs::path root = MakeEuroc(dir);
  test::WriteText(root / "mav0" / "imu0" / "data.csv",
                  "#t\n1000000000,0,0,0,0,0,9.8\n1000000000,0,0,0,0,0,9.8\n");
  const std::string e = ErrorOf([&] { OpenDataset(root); });
  EXPECT_NE(e.find("imu0/data.csv:3: duplicate timestamp"), std::string::npos) << e;
}

TEST(DatasetBadInput, NanInImu) {
  test::TempDir dir;
  const fs::path root = MakeEuroc(dir);
  test::WriteText(root / "mav0" / "imu0" / "data.csv",
                  "#t\n1000000000,0,0,0,0,0,9.8\n1005000000,0,nan,0,0,0,9.8\n");
  const std::string e = ErrorOf([&] { OpenDataset(root); });
  EXPECT_NE(e.find("imu0/data.csv:3: column 3"), std::string::npos) << e;
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
}

TEST(DatasetBadInput, MalformedLine) {
  test::TempDir dir;
  const fs::path root = MakeEuroc(dir);
  test::WriteText(root / "mav0" / "imu0" / "data.csv", "#t\n1000000000,0,0,0\n");
  const std::string e = ErrorOf([&] { OpenDataset(root); });
  EXPECT_NE(e.find("imu0/data.csv:2: expected at least 7 fields, found 4"), std::string::npos) << e;
}

TEST(DatasetBadInput, EmptySequence) {
  test::TempDir dir;
  const fs::path root = MakeEuroc(dir);
  test::WriteText(root / "mav0" / "cam0" / "data.csv", "#timestamp [ns],filename\n");
  const std::string e = ErrorOf([&] { OpenDataset(root); });
  EXPECT_NE(e.find("empty sequence"), std::string::npos) << e;
}

TEST(DatasetBadInput, TruncatedAndUnreadableImages) {
  test::TempDir dir;
  const fs::path root = MakeEuroc(dir);
  auto d = OpenDataset(root);
  const fs::path png = d->cameras()[0].records[1].path;
  EXPECT_EQ(LoadImage(png, ImageLoadMode::kGray).cols, 64);
  const auto size = fs::file_size(png);
  fs::resize_file(png, size / 2);
  EXPECT_NE(ErrorOf([&] { LoadImage(png, ImageLoadMode::kGray); }).find("truncated PNG"),
            std::string::npos);
  test::WriteText(png, "not an image at all");
  EXPECT_NE(ErrorOf([&] { LoadImage(png, ImageLoadMode::kGray); }).find("unreadable"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { LoadDepthMetres(png.string() + ".none", 5000); }).find("does not exist"),
            std::string::npos);
}

TEST(DatasetBadInput, UnknownTypeOption) {
  test::TempDir dir;
  DatasetOptions o;
  o.type = "rosbag2";
  EXPECT_NE(ErrorOf([&] { OpenDataset(MakeEuroc(dir), o); }).find("unknown data set type"),
            std::string::npos);
}

}  // namespace
}  // namespace inspectmap
