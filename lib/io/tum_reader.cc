// TUM RGB-D layout: rgb.txt, depth.txt, groundtruth.txt, depth factor 5000.
#include "io/dataset_readers.h"
#include "io/trajectory.h"
#include "sensors/calibration.h"
#include "util/text_file.h"

namespace inspectmap::internal {

namespace fs = std::filesystem;

namespace {

// "timestamp filename" lines, seconds, file names relative to the data set root.
ImageStream ReadTumList(const fs::path& root, const std::string& file, const std::string& name) {
  ImageStream stream;
  stream.name = name;
  stream.index = root / file;
  TextFileReader reader(stream.index);
  std::vector<std::string_view> f;
  while (reader.Next(&f)) {
    reader.RequireFields(f, 2);
    ImageRecord r;
    r.t_ns = reader.ParseSeconds(f[0], 1);
    CheckIncreasing(reader.path(), reader.line_number(),
                    stream.records.empty() ? 0 : stream.records.back().t_ns, r.t_ns,
                    stream.records.empty());
    r.path = root / std::string(f[1]);
    std::error_code ec;
    r.present = fs::is_regular_file(r.path, ec);
    r.line = reader.line_number();
    stream.records.push_back(std::move(r));
  }
  return stream;
}

std::string PresetFromFolder(const fs::path& root) {
  const std::string name = fs::absolute(root).lexically_normal().filename().string().empty()
                               ? fs::absolute(root).lexically_normal().parent_path().filename().string()
                               : fs::absolute(root).lexically_normal().filename().string();
  for (const char* fr : {"freiburg1", "freiburg2", "freiburg3"}) {
    if (name.find(fr) != std::string::npos) return std::string("fr") + fr[8];
  }
  return "";
}

}  // namespace

std::unique_ptr<Dataset> ReadTum(const fs::path& root, const DatasetOptions& options) {
  DatasetBuilder builder(DatasetType::kTum, root);
  std::error_code cal_ec;
  if (!options.calibration.empty()) {
    builder.rig() = ReadRigYaml(options.calibration);
  } else if (fs::is_regular_file(root / "calibration.yaml", cal_ec)) {
    // A rig file beside rgb.txt (written by `inspectmap simulate --format tum`).
    builder.rig() = ReadRigYaml(root / "calibration.yaml");
  } else {
    std::string preset = options.tum_preset;
    if (preset == "auto") preset = PresetFromFolder(root);
    if (preset.empty())
      throw InputError(root.string(), 0,
                       "missing calibration: the folder name does not say freiburg1/2/3; pass "
                       "--calibration RIG.yaml or --tum-preset fr1|fr2|fr3");
    builder.rig() = ReadRigYaml(ConfigDir() / "tum" / (preset + ".yaml"));
  }
  if (builder.rig().cameras.empty())
    throw InputError(root.string(), 0, "missing calibration: the rig has no camera");
  builder.rig().cameras.resize(1);  // TUM: one colour camera, depth registered to it
  if (!builder.rig().depth) builder.rig().depth = DepthCalibration{};

  builder.AddCamera(ReadTumList(root, "rgb.txt", "rgb"));
  builder.SetDepth(ReadTumList(root, "depth.txt", "depth"));

  std::error_code ec;
  if (!options.ground_truth.empty()) {
    builder.SetGroundTruth(ReadTrajectory(options.ground_truth), options.ground_truth);
  } else if (fs::is_regular_file(root / "groundtruth.txt", ec)) {
    TrajectoryReadOptions ro;
    ro.format = TrajectoryFormat::kTum;
    builder.SetGroundTruth(ReadTrajectory(root / "groundtruth.txt", ro),
                           (root / "groundtruth.txt").string());
  }
  auto dataset = builder.Finish();
  return dataset;
}

}  // namespace inspectmap::internal
