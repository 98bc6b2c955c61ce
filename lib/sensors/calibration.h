// Sensor rig calibration: cameras, IMU, wheel odometry and depth, and the readers
// for the calibration formats inspectmap meets (EuRoC / Kalibr sensor.yaml, KITTI
// calib.txt, and our own rig YAML).
//
// Frames: every sensor pose is given as body_from_<sensor>, the SE3 that maps a
// point in the sensor frame to the body frame (p_body = T * p_sensor), translation
// in metres. For EuRoC this is the file's T_BS.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "geometry/se3.h"
#include "sensors/camera.h"
#include "util/options.h"

namespace inspectmap {

// Continuous-time IMU noise (Kalibr / EuRoC conventions). Defaults: EuRoC ADIS16448.
struct ImuNoise {
  double gyro_noise_density = 1.6968e-04;  // White gyro noise [rad/s/sqrt(Hz)].
  double gyro_random_walk = 1.9393e-05;    // Gyro bias random walk [rad/s^2/sqrt(Hz)].
  double accel_noise_density = 2.0e-3;     // White accel noise [m/s^2/sqrt(Hz)].
  double accel_random_walk = 3.0e-3;       // Accel bias random walk [m/s^3/sqrt(Hz)].
  void Visit(OptionVisitor& v);
  // Throws InputError naming the field unless every value is finite and > 0.
  void Check() const;
};

struct CameraCalibration {
  std::string name;                            // e.g. "cam0"
  std::shared_ptr<const CameraModel> camera;   // never null once read
  SE3 body_from_camera;                        // camera -> body [m]
  double rate_hz = 0;                          // frame rate [Hz], 0 = unknown
};

struct ImuCalibration {
  std::string name;   // e.g. "imu0"
  ImuNoise noise;
  SE3 body_from_imu;  // imu -> body [m]
  double rate_hz = 200;  // sample rate [Hz]
};

// Differential-drive wheel odometry.
struct WheelCalibration {
  double radius_left_m = 0.1;    // Left wheel radius [m].
  double radius_right_m = 0.1;   // Right wheel radius [m].
  double baseline_m = 0.5;       // Distance between the wheel contact points [m].
  int ticks_per_revolution = 0;  // Encoder ticks per turn; 0 = input is angular speed [rad/s].
  double speed_noise_density = 0.01;  // Wheel speed noise [m/s/sqrt(Hz)].
  SE3 body_from_wheel;           // wheel-odometry frame (axle centre) -> body [m]
  double rate_hz = 100;          // sample rate [Hz]
  // Throws InputError naming the field unless radii, baseline, noise and rate are
  // finite and > 0 and ticks_per_revolution >= 0.
  void Check() const;
};

struct DepthCalibration {
  double depth_factor = 5000.0;  // Raw depth units per metre (TUM: 5000, 16-bit PNG).
  double max_depth_m = 10.0;     // Depths beyond this are treated as invalid [m].
};

struct SensorRig {
  std::vector<CameraCalibration> cameras;
  std::optional<ImuCalibration> imu;
  std::optional<WheelCalibration> wheel;
  std::optional<DepthCalibration> depth;
  // Multi-line human-readable summary (one line per sensor, with extrinsics).
  std::string Summary() const;
};

// EuRoC / Kalibr-style sensor.yaml of a camera (sensor_type: camera; keys T_BS
// {rows, cols, data}, rate_hz, resolution [w, h], camera_model, intrinsics
// [fx, fy, cx, cy], distortion_model, distortion_coefficients). The OpenCV-style
// "%YAML:1.0" first line is accepted. Throws InputError naming the file and the
// missing/bad key.
CameraCalibration ReadEurocCameraYaml(const std::filesystem::path& sensor_yaml);
// EuRoC imu0/sensor.yaml (T_BS, rate_hz, gyroscope_noise_density,
// gyroscope_random_walk, accelerometer_noise_density, accelerometer_random_walk).
ImuCalibration ReadEurocImuYaml(const std::filesystem::path& sensor_yaml);

// Inspection-run wheel calibration `wheel0/sensor.yaml` (docs/formats.md):
// sensor_type: wheel, T_BS (body_from_wheel, optional), rate_hz, radius_left_m,
// radius_right_m, baseline_m, ticks_per_revolution, speed_noise_density. Unknown keys
// and bad values are InputErrors naming the file and line.
WheelCalibration ReadWheelSensorYaml(const std::filesystem::path& sensor_yaml);
// Inspection-run depth calibration `depth0/sensor.yaml`: depth_factor, max_depth_m.
DepthCalibration ReadDepthSensorYaml(const std::filesystem::path& sensor_yaml);

// The text of each sensor.yaml above, read back by the readers to the same values
// (numbers at full precision). `comment` ("" = none) becomes a `comment:` line.
std::string EurocCameraYaml(const CameraCalibration& calibration, const std::string& comment);
std::string EurocImuYaml(const ImuCalibration& calibration, const std::string& comment);
std::string WheelSensorYaml(const WheelCalibration& calibration, const std::string& comment);
std::string DepthSensorYaml(const DepthCalibration& calibration, const std::string& comment);

// Our own rig YAML (example: configs/rigs/example_rig.yaml). All sections optional:
//
//   cameras:
//     - name: cam0
//       model: radtan                 # pinhole | radtan | equidistant
//       width: 752                    # [px]
//       height: 480                   # [px]
//       intrinsics: [fx, fy, cx, cy]  # [px]
//       distortion: [k1, k2, p1, p2]  # optional (empty for pinhole)
//       body_from_camera:             # optional (identity); either a 4x4 row-major
//         [r00, r01, r02, tx, ..., 0, 0, 0, 1]   # list of 16 numbers, or
//         # {quaternion_wxyz: [w, x, y, z], translation: [x, y, z]}  [m]
//       rate_hz: 20                   # optional [Hz]
//   imu:
//     name: imu0
//     gyro_noise_density: 1.6968e-04  # ImuNoise fields, all optional
//     ...
//     body_from_imu: ...              # as above
//     rate_hz: 200
//   wheel:                            # WheelCalibration fields, body_from_wheel
//     radius_left_m: 0.1
//     ...
//   depth:
//     depth_factor: 5000              # raw units per metre
//     max_depth_m: 10                 # [m]
//
// Unknown keys, wrong types and non-finite numbers are InputErrors naming the key,
// the file and the line; the sensors are validated (MakeCameraModel, Check()).
SensorRig ReadRigYaml(const std::filesystem::path& path);
// The rig as rig YAML text; round-trips through ReadRigYaml (full precision).
std::string RigToYaml(const SensorRig& rig);

// KITTI odometry calib.txt: lines "P0: 12 numbers" (labelled) or lines of 12
// numbers (unlabelled, in order P0, P1, ...); "Tr:" (velodyne -> cam0) and other
// labels are accepted and ignored. Returns the projection matrices P0..P3 (3x4,
// [px]; the rectified stereo baseline of Pi is -Pi(0,3) / Pi(0,0) [m]). Throws
// InputError (file, line) on a malformed line or if no P matrix is present.
std::vector<Eigen::Matrix<double, 3, 4>> ReadKittiCalib(const std::filesystem::path& calib_txt);

}  // namespace inspectmap
