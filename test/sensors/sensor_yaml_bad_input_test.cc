// Bad sensor.yaml (EuRoC camera / IMU, wheel, depth) and rig YAML files, one named
// test per case: a valid file has one line replaced, and the reader must throw an
// InputError whose what() starts with "FILE:LINE: " (or "FILE: ") and says what is
// wrong.
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "sensors/calibration.h"
#include "support/bad_input.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

// ---- Valid files (line numbers matter: cases replace single lines) ----------

const char* kCameraYaml =
    "%YAML:1.0\n"            // 1
    "sensor_type: camera\n"  // 2
    "T_BS:\n"                // 3
    "  cols: 4\n"            // 4
    "  rows: 4\n"            // 5
    "  data: [1.0, 0.0, 0.0, 0.1, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"  // 6
    "rate_hz: 20\n"                                     // 7
    "resolution: [64, 48]\n"                            // 8
    "camera_model: pinhole\n"                           // 9
    "intrinsics: [50.0, 50.0, 32.0, 24.0]\n"            // 10
    "distortion_model: radial-tangential\n"             // 11
    "distortion_coefficients: [0.0, 0.0, 0.0, 0.0]\n";  // 12

const char* kImuYaml =
    "%YAML:1.0\n"         // 1
    "sensor_type: imu\n"  // 2
    "T_BS:\n"             // 3
    "  cols: 4\n"         // 4
    "  rows: 4\n"         // 5
    "  data: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0]\n"  // 6
    "rate_hz: 200\n"                         // 7
    "gyroscope_noise_density: 1.6968e-04\n"  // 8
    "gyroscope_random_walk: 1.9393e-05\n"    // 9
    "accelerometer_noise_density: 2.0e-3\n"  // 10
    "accelerometer_random_walk: 3.0e-3\n";   // 11

const char* kWheelYaml =
    "sensor_type: wheel\n"     // 1
    "rate_hz: 100\n"           // 2
    "radius_left_m: 0.075\n"   // 3
    "radius_right_m: 0.076\n"  // 4
    "baseline_m: 0.42\n";      // 5

const char* kDepthYaml =
    "sensor_type: depth\n"  // 1
    "depth_factor: 5000\n"  // 2
    "max_depth_m: 8\n";     // 3

const char* kRigYaml =
    "cameras:\n"                                                                      // 1
    "  - name: left\n"                                                                // 2
    "    model: pinhole\n"                                                            // 3
    "    width: 64\n"                                                                 // 4
    "    height: 48\n"                                                                // 5
    "    intrinsics: [50, 50, 32, 24]\n"                                              // 6
    "  - name: right\n"                                                               // 7
    "    model: pinhole\n"                                                            // 8
    "    width: 64\n"                                                                 // 9
    "    height: 48\n"                                                                // 10
    "    intrinsics: [50, 50, 32, 24]\n"                                              // 11
    "    body_from_camera: [1, 0, 0, 0.1,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]\n";  // 12

enum class Kind { kCamera, kImu, kWheel, kDepth, kRig };

const char* BaseOf(Kind k) {
  switch (k) {
    case Kind::kCamera:
      return kCameraYaml;
    case Kind::kImu:
      return kImuYaml;
    case Kind::kWheel:
      return kWheelYaml;
    case Kind::kDepth:
      return kDepthYaml;
    case Kind::kRig:
      return kRigYaml;
  }
  return "";
}

fs::path PathOf(const fs::path& dir, Kind k) {
  switch (k) {
    case Kind::kCamera:
      return dir / "cam0" / "sensor.yaml";
    case Kind::kImu:
      return dir / "imu0" / "sensor.yaml";
    case Kind::kWheel:
      return dir / "wheel0" / "sensor.yaml";
    case Kind::kDepth:
      return dir / "depth0" / "sensor.yaml";
    case Kind::kRig:
      return dir / "rig.yaml";
  }
  return dir;
}

void Read(Kind k, const fs::path& path) {
  switch (k) {
    case Kind::kCamera:
      ReadEurocCameraYaml(path);
      break;
    case Kind::kImu:
      ReadEurocImuYaml(path);
      break;
    case Kind::kWheel:
      ReadWheelSensorYaml(path);
      break;
    case Kind::kDepth:
      ReadDepthSensorYaml(path);
      break;
    case Kind::kRig:
      ReadRigYaml(path);
      break;
  }
}

// `base` with its 1-based line `line` replaced by `text` (line past the end: appended).
std::string Edit(Kind k, int line, const std::string& text) {
  std::istringstream in(BaseOf(k));
  std::string out, l;
  int n = 0;
  while (std::getline(in, l)) out += (++n == line ? text : l) + "\n";
  if (line > n) out += text + "\n";
  return out;
}

struct Case {
  Case(std::string name, Kind kind, std::optional<std::string> content, int64_t line,
       std::string phrase)
      : name(std::move(name)),
        kind(kind),
        content(std::move(content)),
        line(line),
        phrase(std::move(phrase)) {}
  std::string name;
  Kind kind;
  std::optional<std::string> content;  // nullopt: the file is absent
  int64_t line;                        // 1-based line of the error (0 = not line-specific)
  std::string phrase;                  // what the message must say
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> Cases() {
  using K = Kind;
  std::vector<Case> c;
  // -- EuRoC camera sensor.yaml --
  c.emplace_back("CameraSensorTypeMismatch", K::kCamera, Edit(K::kCamera, 2, "sensor_type: imu"), 2,
                 "key 'sensor_type' is 'imu', expected 'camera'");
  c.emplace_back("CameraUnsupportedCameraModel", K::kCamera,
                 Edit(K::kCamera, 9, "camera_model: omni"), 9,
                 "key 'camera_model': unsupported model 'omni' (only pinhole with "
                 "radtan/equidistant distortion)");
  c.emplace_back("CameraUnknownDistortionModel", K::kCamera,
                 Edit(K::kCamera, 11, "distortion_model: fov"), 11,
                 "key 'distortion_model': unknown camera model 'fov'");
  c.emplace_back("CameraTbsThreeRows", K::kCamera, Edit(K::kCamera, 5, "  rows: 3"), 4,
                 "key 'T_BS' must be a 4x4 matrix");
  c.emplace_back("CameraTbsTwelveNumbers", K::kCamera,
                 Edit(K::kCamera, 6, "  data: [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0]"), 6,
                 "key 'T_BS.data' must hold 16 numbers, got 12");
  c.emplace_back(
      "CameraTbsLastRowNot0001", K::kCamera,
      Edit(K::kCamera, 6, "  data: [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0.5, 1]"), 4,
      "key 'T_BS': last row of the 4x4 transform must be 0 0 0 1");
  c.emplace_back("CameraTbsScaledRotation", K::kCamera,
                 Edit(K::kCamera, 6, "  data: [2, 0, 0, 0,  0, 2, 0, 0,  0, 0, 2, 0,  0, 0, 0, 1]"),
                 4, "key 'T_BS': rotation part is not a rotation matrix");
  c.emplace_back(
      "CameraTbsReflection", K::kCamera,
      Edit(K::kCamera, 6, "  data: [1, 0, 0, 0,  0, 1, 0, 0,  0, 0, -1, 0,  0, 0, 0, 1]"), 4,
      "key 'T_BS': rotation part is not a rotation matrix");
  c.emplace_back("CameraNanIntrinsics", K::kCamera,
                 Edit(K::kCamera, 10, "intrinsics: [.nan, 50.0, 32.0, 24.0]"), 10,
                 "key 'intrinsics' must be finite, got '.nan'");
  c.emplace_back("CameraInfRate", K::kCamera, Edit(K::kCamera, 7, "rate_hz: .inf"), 7,
                 "key 'rate_hz' must be finite, got '.inf'");
  c.emplace_back("CameraZeroFocalLength", K::kCamera,
                 Edit(K::kCamera, 10, "intrinsics: [0.0, 50.0, 32.0, 24.0]"), 10,
                 "radtan camera: focal lengths must be finite and positive");
  c.emplace_back("CameraInvalidYamlSyntax", K::kCamera,
                 Edit(K::kCamera, 8, "resolution: [64, 48]]"), 8, "invalid YAML");
  c.emplace_back("CameraDocumentNotAMapping", K::kCamera, "- 64\n- 48\n", 1,
                 "document must be a mapping");
  c.emplace_back("CameraFileMissing", K::kCamera, std::nullopt, 0, "file does not exist");
  c.emplace_back("CameraFractionalResolution", K::kCamera,
                 Edit(K::kCamera, 8, "resolution: [64.5, 48]"), 8, "resolution");
  c.emplace_back("CameraNegativeRate", K::kCamera, Edit(K::kCamera, 7, "rate_hz: -20"), 7,
                 "rate_hz");

  // -- EuRoC IMU sensor.yaml --
  c.emplace_back("ImuSensorTypeMismatch", K::kImu, Edit(K::kImu, 2, "sensor_type: camera"), 2,
                 "key 'sensor_type' is 'camera', expected 'imu'");
  c.emplace_back("ImuNanNoiseDensity", K::kImu, Edit(K::kImu, 8, "gyroscope_noise_density: .nan"),
                 8, "key 'gyroscope_noise_density' must be finite, got '.nan'");
  c.emplace_back("ImuRateNotANumber", K::kImu, Edit(K::kImu, 7, "rate_hz: fast"), 7,
                 "key 'rate_hz' must be a number, got 'fast'");
  c.emplace_back("ImuNegativeNoiseDensity", K::kImu,
                 Edit(K::kImu, 10, "accelerometer_noise_density: -2.0e-3"), 10,
                 "key 'accelerometer_noise_density' must be finite and > 0");
  c.emplace_back("ImuZeroRate", K::kImu, Edit(K::kImu, 7, "rate_hz: 0"), 7,
                 "key 'rate_hz' must be finite and > 0");
  c.emplace_back("ImuTbsNotRigid", K::kImu,
                 Edit(K::kImu, 6, "  data: [1, 0.5, 0, 0,  0, 1, 0, 0,  0, 0, 1, 0,  0, 0, 0, 1]"),
                 4, "key 'T_BS': rotation part is not a rotation matrix");

  // -- wheel0/sensor.yaml --
  c.emplace_back("WheelSensorTypeMismatch", K::kWheel, Edit(K::kWheel, 1, "sensor_type: depth"), 1,
                 "key 'sensor_type' is 'depth', expected 'wheel'");
  c.emplace_back("WheelNanRadius", K::kWheel, Edit(K::kWheel, 3, "radius_left_m: .nan"), 3,
                 "key 'radius_left_m' must be finite, got '.nan'");
  c.emplace_back("WheelTbsNotRigid", K::kWheel,
                 Edit(K::kWheel, 6, "T_BS: [2, 0, 0, 0,  0, 2, 0, 0,  0, 0, 2, 0,  0, 0, 0, 1]"), 6,
                 "key 'T_BS': rotation part is not a rotation matrix");

  // -- depth0/sensor.yaml --
  c.emplace_back("DepthSensorTypeMismatch", K::kDepth, Edit(K::kDepth, 1, "sensor_type: camera"), 1,
                 "key 'sensor_type' is 'camera', expected 'depth'");
  c.emplace_back("DepthFactorZero", K::kDepth, Edit(K::kDepth, 2, "depth_factor: 0"), 2,
                 "key 'depth_factor' must be > 0");
  c.emplace_back("DepthFactorNegative", K::kDepth, Edit(K::kDepth, 2, "depth_factor: -5000"), 2,
                 "key 'depth_factor' must be > 0");
  c.emplace_back("DepthMaxDepthZero", K::kDepth, Edit(K::kDepth, 3, "max_depth_m: 0"), 3,
                 "key 'max_depth_m' must be > 0");
  c.emplace_back("DepthFactorNan", K::kDepth, Edit(K::kDepth, 2, "depth_factor: .nan"), 2,
                 "key 'depth_factor' must be finite, got '.nan'");
  c.emplace_back("DepthFactorNotANumber", K::kDepth, Edit(K::kDepth, 2, "depth_factor: high"), 2,
                 "key 'depth_factor' must be a number, got 'high'");
  c.emplace_back("DepthUnknownKey", K::kDepth, Edit(K::kDepth, 4, "depth_scale: 1000"), 4,
                 "unknown key 'depth_scale'");
  // yaml-cpp notices the unclosed '[' on the next line (3).
  c.emplace_back("DepthInvalidYamlSyntax", K::kDepth, Edit(K::kDepth, 2, "depth_factor: [5000"), 3,
                 "invalid YAML: end of sequence flow not found");

  // -- rig YAML --
  c.emplace_back("RigDuplicateCameraName", K::kRig, Edit(K::kRig, 7, "  - name: left"), 7,
                 "duplicate camera name 'left'");
  c.emplace_back(
      "RigBodyFromCameraNotRigid", K::kRig,
      Edit(K::kRig, 12,
           "    body_from_camera: [1, 0, 0, 0.1,  0, 1, 0, 0,  0, 0, 3, 0,  0, 0, 0, 1]"),
      12, "key 'cameras[1].body_from_camera': rotation part is not a rotation matrix");
  c.emplace_back(
      "RigBodyFromCameraLastRowNot0001", K::kRig,
      Edit(K::kRig, 12,
           "    body_from_camera: [1, 0, 0, 0.1,  0, 1, 0, 0,  0, 0, 1, 0,  1, 0, 0, 1]"),
      12, "key 'cameras[1].body_from_camera': last row of the 4x4 transform must be 0 0 0 1");
  c.emplace_back("RigBodyFromCameraNotAnArray", K::kRig,
                 Edit(K::kRig, 12, "    body_from_camera: [1, 0, 0, 0.1]"), 12,
                 "key 'cameras[1].body_from_camera' must hold 16 numbers, got 4");
  c.emplace_back("RigNanIntrinsics", K::kRig,
                 Edit(K::kRig, 6, "    intrinsics: [50, .nan, 32, 24]"), 6,
                 "key 'cameras[0].intrinsics' must be finite, got '.nan'");
  c.emplace_back("RigCamerasNotAList", K::kRig, "cameras: {name: left}\n", 1,
                 "key 'cameras' must be a list of cameras");
  c.emplace_back("RigFileMissing", K::kRig, std::nullopt, 0, "file does not exist");
  return c;
}

class SensorYamlBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(SensorYamlBadInput, ThrowsInputErrorNamingFileLineAndProblem) {
  const Case& c = GetParam();
  test::TempDir dir;
  const fs::path path = PathOf(dir.path(), c.kind);
  // The unedited file reads: the error below comes from the one edit.
  test::WriteText(path, BaseOf(c.kind));
  ASSERT_NO_THROW(Read(c.kind, path));
  if (c.content)
    test::WriteText(path, *c.content);
  else
    fs::remove(path);
  test::ExpectInputError([&] { Read(c.kind, path); }, path.string(), c.line, c.phrase, dir.path());
}

INSTANTIATE_TEST_SUITE_P(SensorYaml, SensorYamlBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace inspectmap
