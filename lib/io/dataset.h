// Recorded runs behind one interface.
//
// A Dataset holds the index of a recording — per-sensor lists of timestamps and
// image file names, the IMU and wheel samples (small numeric streams), the sensor
// rig and the optional ground truth — but never the images themselves: images are
// loaded on demand (io/image_io.h), so a 3000-frame sequence does not sit in memory.
// A DatasetCursor walks all streams merged in time order.
//
// Supported layouts (docs/formats.md): EuRoC ASL (`mav0/cam0`, ...), TUM RGB-D
// (`rgb.txt`, `depth.txt`), KITTI odometry (`image_0`, `calib.txt`, `times.txt`) and
// the inspection-run layout (ASL + `wheel0/` + optional `depth0/`).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "io/trajectory.h"
#include "sensors/calibration.h"
#include "util/options.h"
#include "util/time.h"

namespace inspectmap {

enum class DatasetType { kAuto, kEuroc, kTum, kKitti, kInspection };
std::string ToString(DatasetType type);
// "auto", "euroc", "tum", "kitti", "inspection"; throws InputError otherwise.
DatasetType DatasetTypeFromString(const std::string& name);

// One image of a camera or depth stream, as listed in the data set's index.
struct ImageRecord {
  TimeNs t_ns = 0;
  std::filesystem::path path;  // absolute or relative to the working directory
  bool present = true;         // false if the index lists a file that does not exist
  int64_t line = 0;            // line of the index file that listed it (for errors)
};

// A time-ordered image stream (a camera, or a depth camera).
struct ImageStream {
  std::string name;               // "cam0", "rgb", "depth", "image_0"
  std::filesystem::path index;    // the file that lists it (data.csv, rgb.txt, times.txt)
  std::vector<ImageRecord> records;
  size_t MissingCount() const;    // records whose file is absent
};

// Left/right stereo pairs (indices into the two streams): each left image with the
// nearest right image within max_gap_ns, each right image used once (as the TUM
// association).
std::vector<std::pair<size_t, size_t>> PairStereo(const ImageStream& left, const ImageStream& right, TimeNs max_gap_ns);

// One IMU reading in the IMU frame.
struct ImuSample {
  TimeNs t_ns = 0;
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();    // angular rate [rad/s]
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();    // specific force [m/s^2]
};

// One differential-drive wheel reading: angular speeds [rad/s], or encoder ticks
// since the start when the wheel calibration has ticks_per_revolution > 0.
struct WheelSample {
  TimeNs t_ns = 0;
  double left = 0.0;
  double right = 0.0;
};

// A colour image with its associated depth image (TUM association by nearest stamp).
struct RgbdPair {
  size_t color_index = 0;  // into cameras()[0].records
  size_t depth_index = 0;  // into depth()->records
  TimeNs gap_ns = 0;       // |t_color - t_depth|
};

struct DatasetOptions {
  std::string type = "auto";      // euroc | tum | kitti | inspection | auto (detect)
  std::string ground_truth;       // trajectory file overriding the data set's own ground truth
  std::string calibration;        // rig YAML overriding/adding calibration (sensors/calibration.h)
  double rgbd_max_gap_s = 0.02;   // largest colour/depth stamp difference for a pair [s]
  std::string tum_preset = "auto";  // fr1 | fr2 | fr3 | auto (from the folder name)

  void Visit(OptionVisitor& v);
  void Check() const;
};

class Dataset {
 public:
  DatasetType type() const { return type_; }
  const std::filesystem::path& root() const { return root_; }
  const SensorRig& rig() const { return rig_; }

  // Camera streams in rig order (rig().cameras[i] calibrates cameras()[i]).
  const std::vector<ImageStream>& cameras() const { return cameras_; }
  // Depth stream of an RGB-D or inspection run, if any.
  const std::optional<ImageStream>& depth() const { return depth_; }
  const std::vector<ImuSample>& imu() const { return imu_; }
  const std::vector<WheelSample>& wheel() const { return wheel_; }
  // Ground truth of the body frame, if the data set has one (or --ground-truth).
  const std::optional<Trajectory>& ground_truth() const { return ground_truth_; }
  const std::string& ground_truth_source() const { return ground_truth_source_; }

  // Colour/depth pairs (TUM association: each colour image with the nearest depth
  // image within max_gap, no depth image used twice).
  std::vector<RgbdPair> AssociateRgbd(double max_gap_s) const;

  // Earliest and latest sensor timestamps (images, IMU, wheels).
  TimeNs start_ns() const;
  TimeNs end_ns() const;

  // Warnings collected while opening (e.g. listed images missing on disk).
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  friend class DatasetBuilder;
  DatasetType type_ = DatasetType::kAuto;
  std::filesystem::path root_;
  SensorRig rig_;
  std::vector<ImageStream> cameras_;
  std::optional<ImageStream> depth_;
  std::vector<ImuSample> imu_;
  std::vector<WheelSample> wheel_;
  std::optional<Trajectory> ground_truth_;
  std::string ground_truth_source_;
  std::vector<std::string> warnings_;
};

// Detects the layout of `path` (kAuto if none matches).
DatasetType DetectDatasetType(const std::filesystem::path& path);

// Opens a data set. Throws InputError (naming file and line) for a missing folder,
// missing calibration, malformed index lines, unsorted or duplicate timestamps,
// NaN/Inf values and empty sequences.
std::unique_ptr<Dataset> OpenDataset(const std::filesystem::path& path,
                                     const DatasetOptions& options = {});

// One step of a time-ordered walk over all streams.
struct Measurement {
  enum class Kind { kImage, kDepth, kImu, kWheel };
  Kind kind = Kind::kImage;
  TimeNs t_ns = 0;
  int stream = 0;    // camera index for kImage
  size_t index = 0;  // index into that stream
};

// Walks every stream of a dataset merged by timestamp (ties: IMU, wheel, depth,
// then cameras in order). Missing images are skipped.
class DatasetCursor {
 public:
  explicit DatasetCursor(const Dataset& dataset);
  bool Next(Measurement* m);

 private:
  const Dataset& dataset_;
  std::vector<size_t> camera_pos_;
  size_t depth_pos_ = 0, imu_pos_ = 0, wheel_pos_ = 0;
};

// Builds a Dataset; used by the format readers (io/*_reader.cc).
class DatasetBuilder {
 public:
  explicit DatasetBuilder(DatasetType type, std::filesystem::path root);
  Dataset& dataset() { return *dataset_; }
  SensorRig& rig() { return dataset_->rig_; }
  void AddCamera(ImageStream stream);
  void SetDepth(ImageStream stream);
  void SetImu(std::vector<ImuSample> samples);
  void SetWheel(std::vector<WheelSample> samples);
  void SetGroundTruth(Trajectory trajectory, std::string source);
  void Warn(std::string message);
  std::unique_ptr<Dataset> Finish();

 private:
  std::unique_ptr<Dataset> dataset_;
};

}  // namespace inspectmap
