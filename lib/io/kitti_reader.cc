// KITTI odometry layout: image_0/ (image_1/), calib.txt, times.txt, poses/XX.txt.
#include <cstdio>

#include "io/dataset_readers.h"
#include "io/image_io.h"
#include "io/trajectory.h"
#include "sensors/calibration.h"
#include "util/text_file.h"

namespace inspectmap::internal {

namespace fs = std::filesystem;

namespace {

std::string FrameName(size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06zu.png", i);
  return buf;
}

}  // namespace

std::unique_ptr<Dataset> ReadKitti(const fs::path& root, const DatasetOptions& options) {
  DatasetBuilder builder(DatasetType::kKitti, root);
  std::error_code ec;
  const fs::path times_file = root / "times.txt";
  std::vector<TimeNs> times;
  {
    TextFileReader reader(times_file);
    std::vector<std::string_view> f;
    while (reader.Next(&f)) {
      const TimeNs t = reader.ParseSeconds(f[0], 1);
      CheckIncreasing(reader.path(), reader.line_number(), times.empty() ? 0 : times.back(), t,
                      times.empty());
      times.push_back(t);
    }
    if (times.empty()) throw InputError(times_file.string(), 0, "empty sequence: no timestamps");
  }

  std::vector<Eigen::Matrix<double, 3, 4>> projections;
  if (options.calibration.empty()) {
    if (!fs::is_regular_file(root / "calib.txt", ec))
      throw InputError((root / "calib.txt").string(), 0,
                       "missing calibration (KITTI calib.txt; or pass --calibration RIG.yaml)");
    projections = ReadKittiCalib(root / "calib.txt");
  } else {
    builder.rig() = ReadRigYaml(options.calibration);
  }

  for (int cam = 0; cam < 2; ++cam) {
    const std::string name = "image_" + std::to_string(cam);
    const fs::path dir = root / name;
    if (!fs::is_directory(dir, ec)) continue;
    ImageStream stream;
    stream.name = name;
    stream.index = times_file;
    for (size_t i = 0; i < times.size(); ++i) {
      ImageRecord r;
      r.t_ns = times[i];
      r.path = dir / FrameName(i);
      r.present = fs::is_regular_file(r.path, ec);
      r.line = static_cast<int64_t>(i) + 1;
      stream.records.push_back(std::move(r));
    }
    // A slice keeps the full times.txt but only the first images: cut the absent tail.
    size_t last_present = stream.records.size();
    while (last_present > 0 && !stream.records[last_present - 1].present) --last_present;
    if (last_present > 0 && last_present < stream.records.size()) {
      builder.Warn(times_file.string() + " lists " + std::to_string(stream.records.size()) +
                   " stamps but " + name + "/ ends at frame " + std::to_string(last_present - 1) +
                   ": using the first " + std::to_string(last_present) + " frames");
      stream.records.resize(last_present);
    }
    if (options.calibration.empty()) {
      if (projections.size() <= static_cast<size_t>(cam))
        throw InputError((root / "calib.txt").string(), 0,
                         "missing calibration: no P" + std::to_string(cam) + " line");
      const Eigen::Matrix<double, 3, 4>& P = projections[cam];
      // Image size from the first present image's header (no full decode).
      int width = 0, height = 0;
      for (const auto& r : stream.records) {
        if (r.present) {
          const auto size = ReadImageSize(r.path);
          width = size.first;
          height = size.second;
          break;
        }
      }
      CameraCalibration calib;
      calib.name = name;
      calib.camera = MakeCameraModel(CameraModelType::kPinhole, width, height, P(0, 0), P(1, 1),
                                     P(0, 2), P(1, 2));
      // Rectified rig: camera `cam` sits at x = -P(0,3)/fx in the cam0 (body) frame.
      calib.body_from_camera = SE3(SO3(), Eigen::Vector3d(-P(0, 3) / P(0, 0), 0.0, 0.0));
      calib.rate_hz = 10.0;
      builder.rig().cameras.push_back(std::move(calib));
    }
    builder.AddCamera(std::move(stream));
  }
  if (builder.dataset().cameras().empty())
    throw InputError(root.string(), 0, "empty sequence: no image_0/ folder");

  // Ground truth: --ground-truth, or the devkit's dataset/poses/<seq>.txt.
  fs::path gt = options.ground_truth;
  if (gt.empty()) {
    const fs::path abs = fs::absolute(root).lexically_normal();
    const fs::path candidate = abs.parent_path().parent_path() / "poses" / (abs.filename().string() + ".txt");
    if (fs::is_regular_file(candidate, ec)) gt = candidate;
  }
  if (!gt.empty()) {
    TrajectoryReadOptions ro;
    ro.kitti_times_file = times_file;
    builder.SetGroundTruth(ReadTrajectory(gt, ro), gt.string());
  }
  return builder.Finish();
}

}  // namespace inspectmap::internal
