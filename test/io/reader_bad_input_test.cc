// Bad input for the data set readers (TUM, KITTI, EuRoC / inspection), one named test
// per case: a tiny valid folder is built in a TempDir, one file is mutated, and
// OpenDataset must throw an InputError whose what() starts with "FILE:LINE: " (or
// "FILE: ") and says what is wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "io/dataset.h"
#include "support/bad_input.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;
using test::WriteText;

// ---- Minimal valid layouts --------------------------------------------------

void WritePng(const fs::path& path, int depth_bits = 8, int width = 64, int height = 48) {
  fs::create_directories(path.parent_path());
  const cv::Mat img = depth_bits == 16 ? cv::Mat(height, width, CV_16UC1, cv::Scalar(5000))
                                       : cv::Mat(height, width, CV_8UC1, cv::Scalar(128));
  ASSERT_TRUE(cv::imwrite(path.string(), img)) << path;
}

// TUM: rgb.txt / depth.txt (3 frames each) and a rig file calibration.yaml beside them,
// so that no preset is needed.
const char* kTumCalibration =
    "cameras:\n"
    "  - name: rgb\n"
    "    model: pinhole\n"
    "    width: 64\n"
    "    height: 48\n"
    "    intrinsics: [50, 50, 32, 24]\n"
    "depth:\n"
    "  depth_factor: 5000\n";

const std::vector<std::string> kTumRgbStamps = {"1.000000", "1.050000", "1.100000"};
const std::vector<std::string> kTumDepthStamps = {"1.010000", "1.060000", "1.110000"};

// "# header" then "stamp folder/stamp.png" lines (data lines start at line 2).
std::string TumList(const std::string& folder, const std::vector<std::string>& stamps) {
  std::string s = "# " + folder + " images\n";
  for (const auto& t : stamps) s += t + " " + folder + "/" + t + ".png\n";
  return s;
}

void MakeTum(const fs::path& root) {
  for (const auto& t : kTumRgbStamps) WritePng(root / "rgb" / (t + ".png"));
  for (const auto& t : kTumDepthStamps) WritePng(root / "depth" / (t + ".png"), 16);
  WriteText(root / "rgb.txt", TumList("rgb", kTumRgbStamps));
  WriteText(root / "depth.txt", TumList("depth", kTumDepthStamps));
  WriteText(root / "calibration.yaml", kTumCalibration);
}

// KITTI: times.txt (3 stamps, KITTI's scientific notation), calib.txt with P0 only,
// image_0/000000.png .. 000002.png.
const char* kKittiP0 = "50 0 32 0 0 50 24 0 0 0 1 0";

void MakeKitti(const fs::path& root) {
  WriteText(root / "times.txt", "0.000000e+00\n1.000000e-01\n2.000000e-01\n");
  WriteText(root / "calib.txt", std::string("P0: ") + kKittiP0 + "\n");
  for (const char* f : {"000000.png", "000001.png", "000002.png"}) WritePng(root / "image_0" / f);
}

// EuRoC (as test/io/dataset_test.cc): cam0 with 3 images at 20 Hz, imu0 at 200 Hz.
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

std::string Stamp(int i, int64_t offset = 0) {
  return std::to_string(1000000000LL + i * 50000000LL + offset);
}

void MakeEuroc(const fs::path& root) {
  const fs::path mav0 = root / "mav0";
  std::string csv = "#timestamp [ns],filename\n";
  for (int i = 0; i < 3; ++i) {
    csv += Stamp(i) + "," + Stamp(i) + ".png\n";
    WritePng(mav0 / "cam0" / "data" / (Stamp(i) + ".png"));
  }
  WriteText(mav0 / "cam0" / "data.csv", csv);
  WriteText(mav0 / "cam0" / "sensor.yaml", kCamYaml);
  std::string imu = "#timestamp [ns],wx,wy,wz,ax,ay,az\n";
  for (int i = 0; i < 30; ++i)
    imu += std::to_string(1000000000LL + i * 5000000LL) + ",0,0,0,0,0,9.81\n";
  WriteText(mav0 / "imu0" / "data.csv", imu);
}

// Inspection run: EuRoC plus wheel0/ (10 readings at 100 Hz) and depth0/ (3 depth images).
void MakeInspection(const fs::path& root) {
  MakeEuroc(root);
  const fs::path mav0 = root / "mav0";
  std::string wheel = "#timestamp [ns],left [rad/s],right [rad/s]\n";
  for (int i = 0; i < 10; ++i)
    wheel += std::to_string(1000000000LL + i * 10000000LL) + ",2.0,2.5\n";
  WriteText(mav0 / "wheel0" / "data.csv", wheel);
  WriteText(mav0 / "wheel0" / "sensor.yaml",
            "sensor_type: wheel\nrate_hz: 100\nradius_left_m: 0.075\nradius_right_m: 0.076\n"
            "baseline_m: 0.42\n");
  std::string depth = "#timestamp [ns],filename\n";
  for (int i = 0; i < 3; ++i) {
    depth += Stamp(i, 1000000) + "," + Stamp(i, 1000000) + ".png\n";
    WritePng(mav0 / "depth0" / "data" / (Stamp(i, 1000000) + ".png"), 16);
  }
  WriteText(mav0 / "depth0" / "data.csv", depth);
  WriteText(mav0 / "depth0" / "sensor.yaml", "sensor_type: depth\ndepth_factor: 5000\n");
}

// ---- The cases --------------------------------------------------------------

enum class Layout { kTum, kKitti, kEuroc, kInspection };

const char* TypeName(Layout l) {
  switch (l) {
    case Layout::kTum:
      return "tum";
    case Layout::kKitti:
      return "kitti";
    case Layout::kEuroc:
      return "euroc";
    case Layout::kInspection:
      return "inspection";
  }
  return "auto";
}

struct Case {
  Case(std::string name, Layout layout,
       std::function<void(const std::filesystem::path&, DatasetOptions*)> mutate, std::string file,
       int64_t line, std::string phrase, std::string open = ".")
      : name(std::move(name)),
        layout(layout),
        mutate(std::move(mutate)),
        file(std::move(file)),
        line(line),
        phrase(std::move(phrase)),
        open(std::move(open)) {}
  std::string name;
  Layout layout;
  // Breaks the valid folder `root` (and may set options).
  std::function<void(const fs::path& root, DatasetOptions* options)> mutate;
  std::string file;       // the file the error must name, relative to root ("." = root)
  int64_t line;           // its 1-based line (0 = not line-specific)
  std::string phrase;     // what the message must say
  std::string open;       // what OpenDataset opens, relative to root ("." = root)
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

using Mutate = std::function<void(const fs::path&, DatasetOptions*)>;

// Replaces a whole file.
Mutate Write(const std::string& rel, const std::string& text) {
  return [=](const fs::path& root, DatasetOptions*) { WriteText(root / rel, text); };
}
Mutate Remove(const std::string& rel) {
  return [=](const fs::path& root, DatasetOptions*) { fs::remove_all(root / rel); };
}

const std::string kCam0Csv = "mav0/cam0/data.csv";
const std::string kWheelCsv = "mav0/wheel0/data.csv";
const std::string kDepthCsv = "mav0/depth0/data.csv";

std::vector<Case> Cases() {
  std::vector<Case> c;
  // -- TUM --
  c.push_back(Case("TumRgbTxtMissing", Layout::kTum, Remove("rgb.txt"), "rgb.txt", 0,
                   "file does not exist"));
  c.push_back(Case("TumDepthTxtMissing", Layout::kTum, Remove("depth.txt"), "depth.txt", 0,
                   "file does not exist"));
  c.push_back(Case("TumRgbLineWithoutFilename", Layout::kTum,
                   Write("rgb.txt", "# rgb\n1.000000 rgb/1.000000.png\n1.050000\n"), "rgb.txt", 3,
                   "expected at least 2 fields, found 1"));
  c.push_back(
      Case("TumDepthStampNotANumber", Layout::kTum,
           Write("depth.txt", "# depth\n1.010000 depth/1.010000.png\n1.06x depth/1.060000.png\n"),
           "depth.txt", 3, "column 1: '1.06x' is not a number"));
  c.push_back(Case("TumRgbUnsorted", Layout::kTum,
                   Write("rgb.txt", TumList("rgb", {"1.000000", "1.100000", "1.050000"})),
                   "rgb.txt", 4, "timestamps not sorted: 1050000000 after 1100000000"));
  c.push_back(Case("TumDepthUnsorted", Layout::kTum,
                   Write("depth.txt", TumList("depth", {"1.060000", "1.010000", "1.110000"})),
                   "depth.txt", 3, "timestamps not sorted"));
  c.push_back(Case("TumRgbDuplicateStamp", Layout::kTum,
                   Write("rgb.txt", TumList("rgb", {"1.000000", "1.050000", "1.050000"})),
                   "rgb.txt", 4, "duplicate timestamp 1050000000"));
  c.push_back(Case("TumDepthDuplicateStamp", Layout::kTum,
                   Write("depth.txt", TumList("depth", {"1.010000", "1.010000", "1.110000"})),
                   "depth.txt", 3, "duplicate timestamp 1010000000"));
  c.push_back(Case("TumRgbNanStamp", Layout::kTum,
                   Write("rgb.txt", "# rgb\n1.000000 rgb/1.000000.png\nnan rgb/1.050000.png\n"),
                   "rgb.txt", 3, "column 1: value 'nan' is not finite"));
  c.push_back(Case("TumRgbEmpty", Layout::kTum, Write("rgb.txt", ""), "rgb.txt", 0,
                   "empty sequence: lists no images"));
  c.push_back(Case("TumRgbEveryListedImageAbsent", Layout::kTum, Remove("rgb"), "rgb.txt", 0,
                   "none of the listed images exist on disk"));
  c.push_back(Case("TumDepthEmpty", Layout::kTum, Write("depth.txt", "# depth\n"), "depth.txt", 0,
                   "empty sequence"));
  c.push_back(
      Case("TumDepthEveryListedImageAbsent", Layout::kTum, Remove("depth"), "depth.txt", 0,
           "none of the listed"));
  c.push_back(Case("TumCalibrationInvalidYaml", Layout::kTum,
                   Write("calibration.yaml", "cameras:\n  - name: rgb\n    intrinsics: [50, 50\n"),
                   // yaml-cpp reports the unclosed '[' where the text ends, line 4.
                   "calibration.yaml", 4, "invalid YAML"));
  c.push_back(Case(
      "TumCalibrationBadDepthFactor", Layout::kTum,
      Write(
          "calibration.yaml",
          std::string(kTumCalibration).replace(std::string(kTumCalibration).find("5000"), 4, "0")),
      "calibration.yaml", 8, "depth: option 'depth_factor' must be > 0"));
  c.push_back(Case("TumCalibrationUnknownKey", Layout::kTum,
                   Write("calibration.yaml", std::string(kTumCalibration) + "  max_depth: 4\n"),
                   "calibration.yaml", 9, "unknown key 'depth.max_depth'"));
  c.push_back(Case("TumCalibrationWithoutCamera", Layout::kTum,
                   Write("calibration.yaml", "depth:\n  depth_factor: 5000\n"), ".", 0,
                   "missing calibration: the rig has no camera"));
  c.push_back(Case(
      "TumUnknownPreset", Layout::kTum,
      [](const fs::path& root, DatasetOptions* o) {
        fs::remove(root / "calibration.yaml");
        o->tum_preset = "fr4";
      },
      "", 0, "option 'tum_preset' must be fr1, fr2, fr3 or auto"));

  // -- KITTI --
  c.push_back(Case("KittiCalibTxtMissing", Layout::kKitti, Remove("calib.txt"), "calib.txt", 0,
                   "missing calibration (KITTI calib.txt; or pass --calibration RIG.yaml)"));
  c.push_back(Case("KittiImage0Missing", Layout::kKitti, Remove("image_0"), ".", 0,
                   "empty sequence: no image_0/ folder"));
  c.push_back(Case("KittiTimesTxtMissing", Layout::kKitti, Remove("times.txt"), "times.txt", 0,
                   "file does not exist"));
  c.push_back(Case("KittiTimesTxtEmpty", Layout::kKitti, Write("times.txt", ""), "times.txt", 0,
                   "empty sequence: no timestamps"));
  c.push_back(Case("KittiTimesTxtUnsorted", Layout::kKitti,
                   Write("times.txt", "0.000000e+00\n2.000000e-01\n1.000000e-01\n"), "times.txt", 3,
                   "timestamps not sorted: 100000000 after 200000000"));
  c.push_back(Case("KittiTimesTxtDuplicate", Layout::kKitti,
                   Write("times.txt", "0.000000e+00\n0.000000e+00\n1.000000e-01\n"), "times.txt", 2,
                   "duplicate timestamp 0"));
  c.push_back(Case("KittiTimesTxtGarbled", Layout::kKitti,
                   Write("times.txt", "0.000000e+00\n1.0e-01s\n2.000000e-01\n"), "times.txt", 2,
                   "column 1: '1.0e-01s' is not a number"));
  c.push_back(Case("KittiTimesTxtNan", Layout::kKitti,
                   Write("times.txt", "0.000000e+00\nnan\n2.000000e-01\n"), "times.txt", 2,
                   "is not finite"));
  c.push_back(Case(
      "KittiStereoImage1WithoutP1", Layout::kKitti,
      [](const fs::path& root, DatasetOptions*) {
        for (const char* f : {"000000.png", "000001.png", "000002.png"})
          WritePng(root / "image_1" / f);
      },
      "calib.txt", 0, "missing calibration: no P1 line"));
  c.push_back(Case("KittiCalibP0GivenTwice", Layout::kKitti,
                   Write("calib.txt", std::string("P0: ") + kKittiP0 + "\nP0: " + kKittiP0 + "\n"),
                   "calib.txt", 2, "P0 given twice"));

  // -- EuRoC / inspection --
  c.push_back(Case("EurocCameraFolderWithoutDataCsv", Layout::kEuroc, Remove(kCam0Csv), kCam0Csv, 0,
                   "missing image index (cam0/data.csv)"));
  c.push_back(Case("EurocEveryListedImageAbsent", Layout::kEuroc, Remove("mav0/cam0/data"),
                   kCam0Csv, 0, "none of the listed images exist on disk"));
  c.push_back(
      Case("EurocImageIndexLineWithoutFilename", Layout::kEuroc,
           Write(kCam0Csv, "#timestamp [ns],filename\n1000000000,1000000000.png\n1050000000\n"),
           kCam0Csv, 3, "expected at least 2 fields, found 1"));
  c.push_back(Case("EurocImageIndexTextStamp", Layout::kEuroc,
                   Write(kCam0Csv, "#timestamp [ns],filename\nfirst,1000000000.png\n"), kCam0Csv, 2,
                   "column 1: 'first' is not an integer nanosecond timestamp"));
  c.push_back(Case("EurocImageIndexSecondsStamp", Layout::kEuroc,
                   Write(kCam0Csv, "#timestamp [ns],filename\n1.0,1000000000.png\n"), kCam0Csv, 2,
                   "column 1: '1.0' is not an integer nanosecond timestamp"));
  c.push_back(Case("EurocCam0DuplicateStamps", Layout::kEuroc,
                   Write(kCam0Csv,
                         "#timestamp [ns],filename\n1000000000,1000000000.png\n"
                         "1050000000,1050000000.png\n1050000000,1100000000.png\n"),
                   kCam0Csv, 4, "duplicate timestamp 1050000000"));
  c.push_back(Case("EurocImuHeaderOnly", Layout::kEuroc,
                   Write("mav0/imu0/data.csv", "#timestamp [ns],wx,wy,wz,ax,ay,az\n"),
                   "mav0/imu0/data.csv", 0, "empty"));
  c.push_back(Case(
      "EurocNeitherImagesNorImu", Layout::kEuroc,
      [](const fs::path& root, DatasetOptions*) {
        fs::remove_all(root / "mav0" / "cam0");
        WriteText(root / "mav0" / "imu0" / "data.csv", "#timestamp [ns],wx,wy,wz,ax,ay,az\n");
      },
      "mav0/imu0/data.csv", 0, "empty sequence: no IMU samples"));
  c.push_back(Case(
      "EurocRigFileMissing", Layout::kEuroc,
      [](const fs::path& root, DatasetOptions* o) {
        o->calibration = (root / "nope.yaml").string();
      },
      "nope.yaml", 0, "file does not exist"));
  c.push_back(Case(
      "EurocRigCameraCountDiffers", Layout::kEuroc,
      [](const fs::path& root, DatasetOptions* o) {
        std::string rig = "cameras:\n";
        for (const char* name : {"cam0", "cam1"})
          rig += std::string("  - name: ") + name +
                 "\n    model: pinhole\n    width: 64\n    height: 48\n"
                 "    intrinsics: [50, 50, 32, 24]\n";
        WriteText(root / "rig.yaml", rig);
        o->calibration = (root / "rig.yaml").string();
      },
      ".", 0, "missing calibration: 1 camera streams but 2 calibrated cameras"));
  c.push_back(Case(
      "EurocPathIsAFile", Layout::kEuroc, [](const fs::path&, DatasetOptions*) {}, kCam0Csv, 0,
      "is not a folder (expected a data set folder)", kCam0Csv));
  c.push_back(Case("InspectionWheelFolderWithoutDataCsv", Layout::kInspection, Remove(kWheelCsv),
                   kWheelCsv, 0, "missing wheel readings (wheel0/data.csv)"));
  c.push_back(Case("InspectionDepthFolderWithoutDataCsv", Layout::kInspection, Remove(kDepthCsv),
                   kDepthCsv, 0, "missing depth index (depth0/data.csv)"));
  c.push_back(Case("InspectionWheelHeaderOnly", Layout::kInspection,
                   Write(kWheelCsv, "#timestamp [ns],left [rad/s],right [rad/s]\n"), kWheelCsv, 0,
                   "empty"));
  c.push_back(Case("InspectionWheelDuplicateStamps", Layout::kInspection,
                   Write(kWheelCsv,
                         "#t,l,r\n1000000000,2.0,2.5\n1010000000,2.0,2.5\n"
                         "1010000000,2.0,2.5\n"),
                   kWheelCsv, 4, "duplicate timestamp 1010000000"));
  c.push_back(Case("InspectionWheelUnsorted", Layout::kInspection,
                   Write(kWheelCsv, "#t,l,r\n1010000000,2.0,2.5\n1000000000,2.0,2.5\n"), kWheelCsv,
                   3, "timestamps not sorted"));
  c.push_back(Case("InspectionWheelShortLine", Layout::kInspection,
                   Write(kWheelCsv, "#t,l,r\n1000000000,2.0,2.5\n1010000000,2.0\n"), kWheelCsv, 3,
                   "expected at least 3 fields, found 2"));
  c.push_back(Case("InspectionDepthDuplicateStamps", Layout::kInspection,
                   Write(kDepthCsv,
                         "#timestamp [ns],filename\n1001000000,1001000000.png\n"
                         "1001000000,1051000000.png\n"),
                   kDepthCsv, 3, "duplicate timestamp 1001000000"));
  c.push_back(Case("InspectionDepthLineWithoutFilename", Layout::kInspection,
                   Write(kDepthCsv, "#timestamp [ns],filename\n1001000000\n"), kDepthCsv, 2,
                   "expected at least 2 fields, found 1"));
  c.push_back(Case("InspectionDepthHeaderOnly", Layout::kInspection,
                   Write(kDepthCsv, "#timestamp [ns],filename\n"), kDepthCsv, 0, "empty sequence"));
  c.push_back(
      Case("InspectionDepthEveryListedImageAbsent", Layout::kInspection, Remove("mav0/depth0/data"),
           kDepthCsv, 0, "none of the listed"));
  return c;
}

class ReaderBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(ReaderBadInput, ThrowsInputErrorNamingFileLineAndProblem) {
  const Case& c = GetParam();
  test::TempDir dir;
  const fs::path root = dir / "run";
  switch (c.layout) {
    case Layout::kTum:
      MakeTum(root);
      break;
    case Layout::kKitti:
      MakeKitti(root);
      break;
    case Layout::kEuroc:
      MakeEuroc(root);
      break;
    case Layout::kInspection:
      MakeInspection(root);
      break;
  }
  if (HasFatalFailure()) return;
  DatasetOptions options;
  options.type = TypeName(c.layout);
  // The unmutated folder opens: the error below comes from the one mutation.
  ASSERT_NO_THROW(OpenDataset(root, options)) << "the valid " << options.type << " folder";
  c.mutate(root, &options);
  const fs::path opened = c.open == "." ? root : root / c.open;
  const std::string file = c.file.empty()  ? ""
                           : c.file == "." ? root.string()
                                           : (root / c.file).string();
  test::ExpectInputError([&] { OpenDataset(opened, options); }, file, c.line, c.phrase, dir.path());
}

INSTANTIATE_TEST_SUITE_P(Readers, ReaderBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

// Not an error: imu0/ without sensor.yaml is read with default noise, and says so.
TEST(ReaderWarnings, ImuWithoutSensorYamlWarnsOfDefaultNoise) {
  test::TempDir dir;
  const fs::path root = dir / "run";
  MakeEuroc(root);
  const auto d = OpenDataset(root);
  ASSERT_TRUE(d->rig().imu);
  ASSERT_EQ(d->warnings().size(), 1u);
  EXPECT_EQ(d->warnings()[0], (root / "mav0" / "imu0").string() +
                                  ": no sensor.yaml, IMU noise defaults (ADIS16448) assumed");
}

}  // namespace
}  // namespace inspectmap
