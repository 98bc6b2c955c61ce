// EuRoC ASL and inspection-run layouts (docs/formats.md).
#include <algorithm>

#include "io/dataset_readers.h"
#include "io/trajectory.h"
#include "sensors/calibration.h"

namespace inspectmap::internal {

namespace fs = std::filesystem;

namespace {

// cam0, cam1, ... in numeric order.
std::vector<fs::path> CameraFolders(const fs::path& mav0) {
  std::vector<fs::path> out;
  for (int i = 0; i < 16; ++i) {
    const fs::path p = mav0 / ("cam" + std::to_string(i));
    std::error_code ec;
    if (fs::is_directory(p, ec)) out.push_back(p);
  }
  return out;
}

void RequireFile(const fs::path& path, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path.string(), 0, "missing " + what);
}

}  // namespace

std::unique_ptr<Dataset> ReadEuroc(const fs::path& root, const DatasetOptions& options,
                                   bool inspection) {
  std::error_code ec;
  const fs::path mav0 = fs::is_directory(root / "mav0", ec) ? root / "mav0" : root;
  DatasetBuilder builder(inspection ? DatasetType::kInspection : DatasetType::kEuroc, root);
  const bool rig_override = !options.calibration.empty();
  if (rig_override) builder.rig() = ReadRigYaml(options.calibration);

  for (const fs::path& cam : CameraFolders(mav0)) {
    const std::string name = cam.filename().string();
    RequireFile(cam / "data.csv", "image index (" + name + "/data.csv)");
    builder.AddCamera(ReadAslImageIndex(cam / "data.csv", cam / "data", name));
    if (!rig_override) {
      if (!fs::is_regular_file(cam / "sensor.yaml", ec))
        throw InputError((cam / "sensor.yaml").string(), 0,
                         "missing calibration of " + name + " (pass --calibration RIG.yaml)");
      CameraCalibration calib = ReadEurocCameraYaml(cam / "sensor.yaml");
      calib.name = name;
      builder.rig().cameras.push_back(std::move(calib));
    }
  }

  if (fs::is_regular_file(mav0 / "imu0" / "data.csv", ec)) {
    std::vector<ImuSample> imu = ReadAslImu(mav0 / "imu0" / "data.csv");
    if (imu.empty())
      throw InputError((mav0 / "imu0" / "data.csv").string(), 0, "empty sequence: no IMU samples");
    builder.SetImu(std::move(imu));
    if (!rig_override) {
      if (fs::is_regular_file(mav0 / "imu0" / "sensor.yaml", ec))
        builder.rig().imu = ReadEurocImuYaml(mav0 / "imu0" / "sensor.yaml");
      else {
        builder.rig().imu = ImuCalibration{};
        builder.rig().imu->name = "imu0";
        builder.Warn((mav0 / "imu0").string() +
                     ": no sensor.yaml, IMU noise defaults (ADIS16448) assumed");
      }
    }
  }

  if (inspection) {
    if (fs::is_directory(mav0 / "wheel0", ec)) {
      RequireFile(mav0 / "wheel0" / "data.csv", "wheel readings (wheel0/data.csv)");
      std::vector<WheelSample> wheel = ReadAslWheel(mav0 / "wheel0" / "data.csv");
      if (wheel.empty())
        throw InputError((mav0 / "wheel0" / "data.csv").string(), 0, "empty sequence: no wheel readings");
      builder.SetWheel(std::move(wheel));
      if (!rig_override) {
        if (!fs::is_regular_file(mav0 / "wheel0" / "sensor.yaml", ec))
          throw InputError((mav0 / "wheel0" / "sensor.yaml").string(), 0,
                           "missing wheel calibration (radius, baseline)");
        builder.rig().wheel = ReadWheelSensorYaml(mav0 / "wheel0" / "sensor.yaml");
      }
    }
    if (fs::is_directory(mav0 / "depth0", ec)) {
      RequireFile(mav0 / "depth0" / "data.csv", "depth index (depth0/data.csv)");
      builder.SetDepth(ReadAslImageIndex(mav0 / "depth0" / "data.csv", mav0 / "depth0" / "data",
                                         "depth0"));
      if (!rig_override) {
        builder.rig().depth = fs::is_regular_file(mav0 / "depth0" / "sensor.yaml", ec)
                                  ? ReadDepthSensorYaml(mav0 / "depth0" / "sensor.yaml")
                                  : DepthCalibration{};
      }
    }
  }

  if (!options.ground_truth.empty()) {
    builder.SetGroundTruth(ReadTrajectory(options.ground_truth), options.ground_truth);
  } else {
    for (const char* folder : {"state_groundtruth_estimate0", "gt0"}) {
      const fs::path csv = mav0 / folder / "data.csv";
      if (fs::is_regular_file(csv, ec)) {
        TrajectoryReadOptions ro;
        ro.format = TrajectoryFormat::kEuroc;
        builder.SetGroundTruth(ReadTrajectory(csv, ro), csv.string());
        break;
      }
    }
  }
  return builder.Finish();
}

}  // namespace inspectmap::internal
