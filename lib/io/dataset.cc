#include "io/dataset.h"

#include <algorithm>
#include <cstdlib>
#include <limits>

#include "io/dataset_readers.h"
#include "util/text_file.h"

namespace inspectmap {

std::string ToString(DatasetType type) {
  switch (type) {
    case DatasetType::kAuto: return "auto";
    case DatasetType::kEuroc: return "euroc";
    case DatasetType::kTum: return "tum";
    case DatasetType::kKitti: return "kitti";
    case DatasetType::kInspection: return "inspection";
  }
  return "unknown";
}

DatasetType DatasetTypeFromString(const std::string& name) {
  for (DatasetType t : {DatasetType::kAuto, DatasetType::kEuroc, DatasetType::kTum,
                        DatasetType::kKitti, DatasetType::kInspection}) {
    if (ToString(t) == name) return t;
  }
  throw InputError("unknown data set type '" + name +
                   "' (expected auto, euroc, tum, kitti or inspection)");
}

void DatasetOptions::Visit(OptionVisitor& v) {
  v.Field("type", &type, "euroc | tum | kitti | inspection | auto");
  v.Field("ground_truth", &ground_truth, "trajectory file overriding the data set's ground truth");
  v.Field("calibration", &calibration, "rig YAML overriding the data set's calibration");
  v.Field("rgbd_max_gap_s", &rgbd_max_gap_s, "largest colour/depth stamp difference [s]");
  v.Field("tum_preset", &tum_preset, "fr1 | fr2 | fr3 | auto (from the folder name)");
}

void DatasetOptions::Check() const {
  DatasetTypeFromString(type);
  CheckOption(rgbd_max_gap_s > 0.0 && rgbd_max_gap_s < 1.0, "rgbd_max_gap_s",
              "must be in (0, 1) s");
  CheckOption(tum_preset == "auto" || tum_preset == "fr1" || tum_preset == "fr2" ||
                  tum_preset == "fr3",
              "tum_preset", "must be fr1, fr2, fr3 or auto");
}

size_t ImageStream::MissingCount() const {
  return static_cast<size_t>(
      std::count_if(records.begin(), records.end(), [](const ImageRecord& r) { return !r.present; }));
}

std::vector<std::pair<size_t, size_t>> PairStereo(const ImageStream& left, const ImageStream& right,
                                                  TimeNs max_gap_ns) {
  std::vector<std::pair<size_t, size_t>> pairs;
  size_t j = 0;
  for (size_t i = 0; i < left.records.size(); ++i) {
    const TimeNs t = left.records[i].t_ns;
    while (j + 1 < right.records.size() &&
           std::abs(right.records[j + 1].t_ns - t) <= std::abs(right.records[j].t_ns - t))
      ++j;
    if (j < right.records.size() && std::abs(right.records[j].t_ns - t) <= max_gap_ns &&
        (pairs.empty() || pairs.back().second != j))
      pairs.emplace_back(i, j);
  }
  return pairs;
}

std::vector<RgbdPair> Dataset::AssociateRgbd(double max_gap_s) const {
  std::vector<RgbdPair> pairs;
  if (cameras_.empty() || !depth_) return pairs;
  const TimeNs max_gap = SecondsToNs(max_gap_s);
  const auto& color = cameras_[0].records;
  const auto& depth = depth_->records;
  // Candidate pairs within max_gap, then greedy by smallest gap (TUM associate.py).
  struct Candidate {
    TimeNs gap;
    size_t c, d;
  };
  std::vector<Candidate> candidates;
  size_t lo = 0;
  for (size_t c = 0; c < color.size(); ++c) {
    if (!color[c].present) continue;
    while (lo < depth.size() && depth[lo].t_ns < color[c].t_ns - max_gap) ++lo;
    for (size_t d = lo; d < depth.size() && depth[d].t_ns <= color[c].t_ns + max_gap; ++d) {
      if (!depth[d].present) continue;
      candidates.push_back({std::abs(color[c].t_ns - depth[d].t_ns), c, d});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.gap < b.gap; });
  std::vector<bool> used_c(color.size(), false), used_d(depth.size(), false);
  for (const Candidate& k : candidates) {
    if (used_c[k.c] || used_d[k.d]) continue;
    used_c[k.c] = used_d[k.d] = true;
    pairs.push_back({k.c, k.d, k.gap});
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const RgbdPair& a, const RgbdPair& b) { return a.color_index < b.color_index; });
  return pairs;
}

TimeNs Dataset::start_ns() const {
  TimeNs t = std::numeric_limits<TimeNs>::max();
  for (const auto& s : cameras_)
    if (!s.records.empty()) t = std::min(t, s.records.front().t_ns);
  if (depth_ && !depth_->records.empty()) t = std::min(t, depth_->records.front().t_ns);
  if (!imu_.empty()) t = std::min(t, imu_.front().t_ns);
  if (!wheel_.empty()) t = std::min(t, wheel_.front().t_ns);
  return t == std::numeric_limits<TimeNs>::max() ? 0 : t;
}

TimeNs Dataset::end_ns() const {
  TimeNs t = std::numeric_limits<TimeNs>::min();
  for (const auto& s : cameras_)
    if (!s.records.empty()) t = std::max(t, s.records.back().t_ns);
  if (depth_ && !depth_->records.empty()) t = std::max(t, depth_->records.back().t_ns);
  if (!imu_.empty()) t = std::max(t, imu_.back().t_ns);
  if (!wheel_.empty()) t = std::max(t, wheel_.back().t_ns);
  return t == std::numeric_limits<TimeNs>::min() ? 0 : t;
}

DatasetType DetectDatasetType(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path mav0 = fs::exists(path / "mav0", ec) ? path / "mav0" : path;
  if (fs::exists(mav0 / "cam0" / "data.csv", ec) || fs::exists(mav0 / "imu0" / "data.csv", ec)) {
    if (fs::exists(mav0 / "wheel0", ec) || fs::exists(mav0 / "depth0", ec))
      return DatasetType::kInspection;
    return DatasetType::kEuroc;
  }
  if (fs::exists(path / "rgb.txt", ec) && fs::exists(path / "depth.txt", ec))
    return DatasetType::kTum;
  if (fs::exists(path / "times.txt", ec) &&
      (fs::exists(path / "image_0", ec) || fs::exists(path / "calib.txt", ec)))
    return DatasetType::kKitti;
  return DatasetType::kAuto;
}

std::unique_ptr<Dataset> OpenDataset(const std::filesystem::path& path,
                                     const DatasetOptions& options) {
  options.Check();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path.string(), 0, "data set folder does not exist");
  if (!std::filesystem::is_directory(path, ec))
    throw InputError(path.string(), 0, "is not a folder (expected a data set folder)");
  DatasetType type = DatasetTypeFromString(options.type);
  if (type == DatasetType::kAuto) {
    type = DetectDatasetType(path);
    if (type == DatasetType::kAuto)
      throw InputError(path.string(), 0,
                       "not a known data set layout (expected EuRoC mav0/, TUM rgb.txt+depth.txt, "
                       "KITTI times.txt+image_0/, or an inspection run; see docs/formats.md)");
  }
  std::unique_ptr<Dataset> dataset;
  switch (type) {
    case DatasetType::kEuroc: dataset = internal::ReadEuroc(path, options, false); break;
    case DatasetType::kInspection: dataset = internal::ReadEuroc(path, options, true); break;
    case DatasetType::kTum: dataset = internal::ReadTum(path, options); break;
    case DatasetType::kKitti: dataset = internal::ReadKitti(path, options); break;
    case DatasetType::kAuto: break;
  }
  return dataset;
}

DatasetCursor::DatasetCursor(const Dataset& dataset)
    : dataset_(dataset), camera_pos_(dataset.cameras().size(), 0) {}

bool DatasetCursor::Next(Measurement* m) {
  // Skip missing images so a cursor yields only loadable frames.
  for (size_t c = 0; c < camera_pos_.size(); ++c) {
    const auto& recs = dataset_.cameras()[c].records;
    while (camera_pos_[c] < recs.size() && !recs[camera_pos_[c]].present) ++camera_pos_[c];
  }
  if (dataset_.depth()) {
    const auto& recs = dataset_.depth()->records;
    while (depth_pos_ < recs.size() && !recs[depth_pos_].present) ++depth_pos_;
  }
  bool found = false;
  Measurement best;
  const auto consider = [&](Measurement::Kind kind, TimeNs t, int stream, size_t index) {
    if (!found || t < best.t_ns) {
      best = {kind, t, stream, index};
      found = true;
    }
  };
  if (imu_pos_ < dataset_.imu().size())
    consider(Measurement::Kind::kImu, dataset_.imu()[imu_pos_].t_ns, 0, imu_pos_);
  if (wheel_pos_ < dataset_.wheel().size())
    consider(Measurement::Kind::kWheel, dataset_.wheel()[wheel_pos_].t_ns, 0, wheel_pos_);
  if (dataset_.depth() && depth_pos_ < dataset_.depth()->records.size())
    consider(Measurement::Kind::kDepth, dataset_.depth()->records[depth_pos_].t_ns, 0, depth_pos_);
  for (size_t c = 0; c < camera_pos_.size(); ++c) {
    const auto& recs = dataset_.cameras()[c].records;
    if (camera_pos_[c] < recs.size())
      consider(Measurement::Kind::kImage, recs[camera_pos_[c]].t_ns, static_cast<int>(c),
               camera_pos_[c]);
  }
  if (!found) return false;
  switch (best.kind) {
    case Measurement::Kind::kImu: ++imu_pos_; break;
    case Measurement::Kind::kWheel: ++wheel_pos_; break;
    case Measurement::Kind::kDepth: ++depth_pos_; break;
    case Measurement::Kind::kImage: ++camera_pos_[best.stream]; break;
  }
  *m = best;
  return true;
}

DatasetBuilder::DatasetBuilder(DatasetType type, std::filesystem::path root)
    : dataset_(new Dataset()) {
  dataset_->type_ = type;
  dataset_->root_ = std::move(root);
}
void DatasetBuilder::AddCamera(ImageStream stream) {
  if (stream.MissingCount() > 0)
    Warn(stream.index.string() + ": " + std::to_string(stream.MissingCount()) + " of " +
         std::to_string(stream.records.size()) + " listed images are missing on disk");
  dataset_->cameras_.push_back(std::move(stream));
}
void DatasetBuilder::SetDepth(ImageStream stream) {
  if (stream.MissingCount() > 0)
    Warn(stream.index.string() + ": " + std::to_string(stream.MissingCount()) + " of " +
         std::to_string(stream.records.size()) + " listed depth images are missing on disk");
  dataset_->depth_ = std::move(stream);
}
void DatasetBuilder::SetImu(std::vector<ImuSample> samples) { dataset_->imu_ = std::move(samples); }
void DatasetBuilder::SetWheel(std::vector<WheelSample> samples) {
  dataset_->wheel_ = std::move(samples);
}
void DatasetBuilder::SetGroundTruth(Trajectory trajectory, std::string source) {
  dataset_->ground_truth_ = std::move(trajectory);
  dataset_->ground_truth_source_ = std::move(source);
}
void DatasetBuilder::Warn(std::string message) { dataset_->warnings_.push_back(std::move(message)); }

std::unique_ptr<Dataset> DatasetBuilder::Finish() {
  Dataset& d = *dataset_;
  // An empty sequence is bad input, not a zero-length success.
  bool any_image = false;
  for (const auto& s : d.cameras_) {
    if (s.records.empty()) throw InputError(s.index.string(), 0, "empty sequence: lists no images");
    if (s.MissingCount() == s.records.size())
      throw InputError(s.index.string(), 0, "none of the listed images exist on disk");
    any_image = true;
  }
  if (d.depth_) {
    if (d.depth_->records.empty())
      throw InputError(d.depth_->index.string(), 0, "empty sequence: lists no depth images");
    if (d.depth_->MissingCount() == d.depth_->records.size())
      throw InputError(d.depth_->index.string(), 0, "none of the listed depth images exist on disk");
  }
  if (!any_image && d.imu_.empty())
    throw InputError(d.root_.string(), 0, "empty sequence: no camera images and no IMU samples");
  if (d.rig_.cameras.size() != d.cameras_.size())
    throw InputError(d.root_.string(), 0,
                     "missing calibration: " + std::to_string(d.cameras_.size()) +
                         " camera streams but " + std::to_string(d.rig_.cameras.size()) +
                         " calibrated cameras");
  return std::move(dataset_);
}

namespace internal {

void CheckIncreasing(const std::string& file, int64_t line, TimeNs previous, TimeNs t_ns,
                     bool first) {
  if (first) return;
  if (t_ns == previous)
    throw InputError(file, line, "duplicate timestamp " + std::to_string(t_ns));
  if (t_ns < previous)
    throw InputError(file, line,
                     "timestamps not sorted: " + std::to_string(t_ns) + " after " +
                         std::to_string(previous));
}

std::filesystem::path ConfigDir() {
  if (const char* env = std::getenv("INSPECTMAP_CONFIG_DIR"); env && *env) return env;
  return INSPECTMAP_CONFIG_DIR;
}

ImageStream ReadAslImageIndex(const std::filesystem::path& csv, const std::filesystem::path& data_dir,
                              const std::string& name) {
  ImageStream stream;
  stream.name = name;
  stream.index = csv;
  TextFileReader reader(csv);
  std::vector<std::string_view> f;
  TimeNs previous = 0;
  while (reader.Next(&f)) {
    reader.RequireFields(f, 2);
    ImageRecord r;
    r.t_ns = reader.ParseNanoseconds(f[0], 1);
    CheckIncreasing(reader.path(), reader.line_number(), previous, r.t_ns, stream.records.empty());
    previous = r.t_ns;
    r.path = data_dir / std::string(f[1]);
    std::error_code ec;
    r.present = std::filesystem::is_regular_file(r.path, ec);
    r.line = reader.line_number();
    stream.records.push_back(std::move(r));
  }
  return stream;
}

std::vector<ImuSample> ReadAslImu(const std::filesystem::path& csv) {
  std::vector<ImuSample> out;
  TextFileReader reader(csv);
  std::vector<std::string_view> f;
  while (reader.Next(&f)) {
    reader.RequireFields(f, 7);
    ImuSample s;
    s.t_ns = reader.ParseNanoseconds(f[0], 1);
    CheckIncreasing(reader.path(), reader.line_number(), out.empty() ? 0 : out.back().t_ns, s.t_ns,
                    out.empty());
    for (int i = 0; i < 3; ++i) {
      s.gyro_rad_s[i] = reader.ParseDouble(f[1 + i], 2 + i);
      s.accel_m_s2[i] = reader.ParseDouble(f[4 + i], 5 + i);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<WheelSample> ReadAslWheel(const std::filesystem::path& csv) {
  std::vector<WheelSample> out;
  TextFileReader reader(csv);
  std::vector<std::string_view> f;
  while (reader.Next(&f)) {
    reader.RequireFields(f, 3);
    WheelSample s;
    s.t_ns = reader.ParseNanoseconds(f[0], 1);
    CheckIncreasing(reader.path(), reader.line_number(), out.empty() ? 0 : out.back().t_ns, s.t_ns,
                    out.empty());
    s.left = reader.ParseDouble(f[1], 2);
    s.right = reader.ParseDouble(f[2], 3);
    out.push_back(s);
  }
  return out;
}

}  // namespace internal
}  // namespace inspectmap
