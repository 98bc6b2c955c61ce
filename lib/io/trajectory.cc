#include "io/trajectory.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <initializer_list>
#include <ostream>
#include <sstream>

#include "geometry/interpolation.h"
#include "util/atomic_file.h"
#include "util/error.h"
#include "util/log.h"
#include "util/text_file.h"

namespace inspectmap {

// ---------------------------------------------------------------------------------
// Trajectory

TimeNs Trajectory::start_ns() const {
  IM_CHECK(!poses.empty());
  return poses.front().t_ns;
}

TimeNs Trajectory::end_ns() const {
  IM_CHECK(!poses.empty());
  return poses.back().t_ns;
}

double Trajectory::duration_s() const {
  return poses.size() < 2 ? 0.0 : NsToSeconds(end_ns() - start_ns());
}

double Trajectory::path_length_m() const {
  double length = 0.0;
  for (size_t i = 1; i < poses.size(); ++i)
    length += (poses[i].world_from_body.translation() -
               poses[i - 1].world_from_body.translation())
                  .norm();
  return length;
}

std::optional<SE3> Trajectory::PoseAt(TimeNs t_ns) const {
  if (poses.empty() || t_ns < start_ns() || t_ns > end_ns()) return std::nullopt;
  auto it = std::lower_bound(poses.begin(), poses.end(), t_ns,
                             [](const TrajectoryPose& p, TimeNs t) { return p.t_ns < t; });
  if (it->t_ns == t_ns) return it->world_from_body;
  const TrajectoryPose& b = *it;
  const TrajectoryPose& a = *(it - 1);
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  return Interpolate(a.world_from_body, b.world_from_body, s);
}

// ---------------------------------------------------------------------------------
// Names

namespace {

std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// Shortest text that reads back to exactly `value`.
std::string Num(double value) {
  char buffer[32];
  auto [end, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  IM_CHECK(ec == std::errc());
  return std::string(buffer, end);
}

}  // namespace

std::string ToString(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kAuto: return "auto";
    case TrajectoryFormat::kTum: return "tum";
    case TrajectoryFormat::kEuroc: return "euroc";
    case TrajectoryFormat::kKitti: return "kitti";
    case TrajectoryFormat::kKittiTimed: return "kitti-timed";
  }
  return "?";
}

TrajectoryFormat TrajectoryFormatFromString(std::string_view name) {
  const std::string n = Lower(name);
  if (n == "auto") return TrajectoryFormat::kAuto;
  if (n == "tum") return TrajectoryFormat::kTum;
  if (n == "euroc") return TrajectoryFormat::kEuroc;
  if (n == "kitti") return TrajectoryFormat::kKitti;
  if (n == "kitti-timed" || n == "kitti_timed") return TrajectoryFormat::kKittiTimed;
  throw InputError("unknown trajectory format '" + std::string(name) +
                   "' (expected auto, tum, euroc, kitti or kitti-timed)");
}

std::string ToString(TimeUnit unit) {
  switch (unit) {
    case TimeUnit::kAuto: return "auto";
    case TimeUnit::kSeconds: return "seconds";
    case TimeUnit::kNanoseconds: return "nanoseconds";
  }
  return "?";
}

TimeUnit TimeUnitFromString(std::string_view name) {
  const std::string n = Lower(name);
  if (n == "auto") return TimeUnit::kAuto;
  if (n == "seconds" || n == "s") return TimeUnit::kSeconds;
  if (n == "nanoseconds" || n == "ns") return TimeUnit::kNanoseconds;
  throw InputError("unknown time unit '" + std::string(name) +
                   "' (expected auto, seconds or nanoseconds)");
}

std::string ToString(DuplicateStamps mode) {
  switch (mode) {
    case DuplicateStamps::kAuto: return "auto";
    case DuplicateStamps::kError: return "error";
    case DuplicateStamps::kDrop: return "drop";
  }
  return "?";
}

DuplicateStamps DuplicateStampsFromString(std::string_view name) {
  const std::string n = Lower(name);
  if (n == "auto") return DuplicateStamps::kAuto;
  if (n == "error") return DuplicateStamps::kError;
  if (n == "drop") return DuplicateStamps::kDrop;
  throw InputError("unknown duplicate-stamp mode '" + std::string(name) +
                   "' (expected auto, error or drop)");
}

// ---------------------------------------------------------------------------------
// Reading

namespace {

// One parsed data line before its time is converted.
struct Row {
  int64_t line = 0;
  std::string time_text;  // empty for untimed KITTI
  double time_value = 0.0;
  TrajectoryPose pose;
};

bool IsPlainInteger(std::string_view text) {
  size_t i = (!text.empty() && (text[0] == '-' || text[0] == '+')) ? 1 : 0;
  if (i == text.size()) return false;
  for (; i < text.size(); ++i)
    if (text[i] < '0' || text[i] > '9') return false;
  return true;
}

// "123", "123.456" (rounded to the nearest ns) or e-notation (through double).
std::optional<TimeNs> NanosecondsFromText(std::string_view text) {
  const size_t dot = text.find('.');
  const std::string_view whole = text.substr(0, dot);
  const std::string_view frac = dot == std::string_view::npos ? "" : text.substr(dot + 1);
  const bool frac_digits =
      std::all_of(frac.begin(), frac.end(), [](char c) { return c >= '0' && c <= '9'; });
  if (IsPlainInteger(whole) && frac_digits) {
    std::optional<TimeNs> ns = ParseNanoseconds(whole[0] == '+' ? whole.substr(1) : whole);
    if (!ns) return std::nullopt;  // out of int64 range
    if (!frac.empty() && frac[0] >= '5') *ns += (whole[0] == '-') ? -1 : 1;
    return ns;
  }
  const double value = std::strtod(std::string(text).c_str(), nullptr);
  if (!(std::abs(value) < 9.2e18)) return std::nullopt;
  return static_cast<TimeNs>(std::llround(value));
}

std::optional<TimeNs> SecondsFromText(std::string_view text) {
  if (auto t = ParseSecondsExact(text)) return t;
  const double value = std::strtod(std::string(text).c_str(), nullptr);
  if (!(std::abs(value) < 9.2e9)) return std::nullopt;
  return SecondsToNs(value);
}

size_t ExpectedColumns(TrajectoryFormat format) {
  switch (format) {
    case TrajectoryFormat::kTum: return 8;
    case TrajectoryFormat::kKitti: return 12;
    case TrajectoryFormat::kKittiTimed: return 13;
    default: return 0;  // EuRoC: 8, 11 or 17, fixed by the first line
  }
}

// The comment / header lines before the first data line, lower-cased.
std::string ReadHeader(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line, header;
  for (int i = 0; i < 100 && std::getline(in, line); ++i) {
    const std::vector<std::string_view> fields = SplitFields(line);
    if (fields.empty()) continue;
    if (fields[0][0] != '#' && LooksNumeric(fields[0])) break;
    header += Lower(line) + "\n";
  }
  return header;
}

// True if `header` names the quaternion's x before its w (TUM order x y z w).
bool HeaderHasXyzwOrder(const std::string& header) {
  const auto first = [&](std::initializer_list<const char*> names) {
    size_t best = std::string::npos;
    for (const char* n : names) best = std::min(best, header.find(n));
    return best;
  };
  const size_t w = first({"qw", "q_w", "q_rs_w", "quat_w"});
  const size_t x = first({"qx", "q_x", "q_rs_x", "quat_x"});
  return w != std::string::npos && x != std::string::npos && x < w;
}

TrajectoryFormat DetectFormat(const TextFileReader& reader, size_t columns) {
  if (reader.line().find(',') != std::string::npos) {
    if (columns == 8 || columns == 11 || columns == 17) return TrajectoryFormat::kEuroc;
    reader.Fail("comma-separated line with " + std::to_string(columns) +
                " columns; EuRoC csv has 8, 11 or 17");
  }
  if (columns == 8) return TrajectoryFormat::kTum;
  if (columns == 12) return TrajectoryFormat::kKitti;
  if (columns == 13) return TrajectoryFormat::kKittiTimed;
  reader.Fail("cannot tell the trajectory format from " + std::to_string(columns) +
              " columns (TUM has 8, KITTI 12, KITTI-timed 13, EuRoC csv is comma-separated)");
}

// Unit quaternion from file values; rejects norms outside [0.9, 1.1].
Eigen::Quaterniond CheckedQuaternion(const TextFileReader& reader, double w, double x, double y,
                                     double z) {
  Eigen::Quaterniond q(w, x, y, z);
  const double norm = q.norm();
  if (!(norm >= 0.9 && norm <= 1.1))
    reader.Fail("quaternion norm " + std::to_string(norm) + " is far from 1");
  return q.normalized();
}

SE3 KittiPose(const TextFileReader& reader, const double* v) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = v[4 * r + c];
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double error = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > 0.1 || R.determinant() < 0.0)
    reader.Fail("the 3x3 part is not a rotation matrix (|R^T R - I| = " +
                std::to_string(error) + ")");
  return SE3(T);
}

// Builds the pose of one data line laid out as `format` (fields already counted).
Row ParseRow(const TextFileReader& reader, const std::vector<std::string_view>& f,
             TrajectoryFormat format) {
  Row row;
  row.line = reader.line_number();
  const bool timed = format != TrajectoryFormat::kKitti;
  if (timed) {
    row.time_text = std::string(f[0]);
    row.time_value = reader.ParseDouble(f[0], 1);
  }
  std::array<double, 16> v{};
  const size_t first = timed ? 1 : 0;
  for (size_t i = first; i < f.size(); ++i)
    v[i - first] = reader.ParseDouble(f[i], static_cast<int>(i + 1));
  TrajectoryPose& p = row.pose;
  const Eigen::Vector3d t(v[0], v[1], v[2]);
  switch (format) {
    case TrajectoryFormat::kTum:
      p.world_from_body = SE3(CheckedQuaternion(reader, v[6], v[3], v[4], v[5]), t);
      break;
    case TrajectoryFormat::kEuroc:
      p.world_from_body = SE3(CheckedQuaternion(reader, v[3], v[4], v[5], v[6]), t);
      if (f.size() >= 11) p.velocity_in_world = Eigen::Vector3d(v[7], v[8], v[9]);
      if (f.size() >= 17) {
        p.gyro_bias = Eigen::Vector3d(v[10], v[11], v[12]);
        p.accel_bias = Eigen::Vector3d(v[13], v[14], v[15]);
      }
      break;
    default:
      p.world_from_body = KittiPose(reader, v.data());
      break;
  }
  return row;
}

// Stamps of untimed KITTI poses from times.txt (first rows.size() entries).
void ReadKittiTimes(const std::filesystem::path& file, std::vector<Row>* rows) {
  TextFileReader reader(file);
  std::vector<std::string_view> f;
  size_t n = 0;
  double previous = 0;
  int64_t previous_line = 0;
  while (n < rows->size() && reader.Next(&f)) {
    if (f.size() != 1) reader.Fail("expected one time [s] per line, found " +
                                   std::to_string(f.size()) + " fields");
    const double t = reader.ParseDouble(f[0], 1);
    // Checked here, so that the error names times.txt and its line (not the poses').
    if (n > 0 && t <= previous)
      reader.Fail(t == previous ? "duplicate timestamp " + std::string(f[0]) + " s (also at line " +
                                      std::to_string(previous_line) + ")"
                                : "timestamp goes backwards: " + std::string(f[0]) + " s after line " +
                                      std::to_string(previous_line));
    previous = t;
    previous_line = reader.line_number();
    (*rows)[n].time_value = t;
    (*rows)[n++].time_text = std::string(f[0]);
  }
  if (n < rows->size())
    throw InputError(reader.path(), 0,
                     "has " + std::to_string(n) + " times but the poses file has " +
                         std::to_string(rows->size()) + " poses");
}

TimeUnit DetectUnit(const std::vector<Row>& rows, TrajectoryFormat format) {
  bool all_integer = true;
  for (const Row& r : rows) {
    if (std::abs(r.time_value) > 1e12) return TimeUnit::kNanoseconds;
    all_integer = all_integer && IsPlainInteger(r.time_text);
  }
  return format == TrajectoryFormat::kEuroc && all_integer ? TimeUnit::kNanoseconds
                                                           : TimeUnit::kSeconds;
}

std::string GuessProducer(const std::filesystem::path& path, TrajectoryFormat format) {
  const std::string name = path.filename().string();
  const std::string parent = path.parent_path().filename().string();
  const auto ends_with_txt = name.size() > 4 && name.ends_with(".txt");
  if (name == "CameraTrajectory.txt") return "ORB-SLAM3 CameraTrajectory";
  if (name == "KeyFrameTrajectory.txt") return "ORB-SLAM3 KeyFrameTrajectory";
  if (ends_with_txt && name.starts_with("f_"))
    return "ORB-SLAM3 EuRoC-mode frame trajectory (f_*.txt)";
  if (ends_with_txt && name.starts_with("kf_"))
    return "ORB-SLAM3 EuRoC-mode keyframe trajectory (kf_*.txt)";
  if (name == "data.csv" && (parent == "state_groundtruth_estimate0" || parent == "gt0"))
    return "EuRoC ground truth";
  if (name == "groundtruth.txt") return "TUM RGB-D ground truth";
  if (name == "stamped_groundtruth.txt") return "rpg_trajectory_evaluation ground truth";
  if (name == "stamped_traj_estimate.txt") return "rpg_trajectory_evaluation estimate";
  if (format == TrajectoryFormat::kKitti && name.size() == 6 && ends_with_txt &&
      std::isdigit(static_cast<unsigned char>(name[0])) &&
      std::isdigit(static_cast<unsigned char>(name[1])))
    return "KITTI odometry poses";
  return "";
}

std::string Layout(TrajectoryFormat format, size_t columns, const TrajectoryReadOptions& o) {
  switch (format) {
    case TrajectoryFormat::kTum: return "TUM (t tx ty tz qx qy qz qw)";
    case TrajectoryFormat::kEuroc:
      return columns == 17   ? "EuRoC csv (t, p xyz, q wxyz, v xyz, b_w xyz, b_a xyz)"
             : columns == 11 ? "EuRoC csv (t, p xyz, q wxyz, v xyz)"
                             : "EuRoC csv (t, p xyz, q wxyz)";
    case TrajectoryFormat::kKitti:
      return o.kitti_times_file.empty()
                 ? "KITTI (3x4 row-major), t = frame index * " + Num(o.kitti_period_s) + " s"
                 : "KITTI (3x4 row-major), times from " + o.kitti_times_file.string();
    case TrajectoryFormat::kKittiTimed: return "KITTI-timed (t + 3x4 row-major)";
    default: return "?";
  }
}

}  // namespace

Trajectory ReadTrajectory(const std::filesystem::path& path, const TrajectoryReadOptions& options,
                          TrajectoryReadInfo* info) {
  const std::string file = path.string();
  TextFileReader reader(path);
  TrajectoryFormat format = options.format;
  size_t columns = ExpectedColumns(format);
  std::vector<Row> rows;
  std::vector<std::string_view> fields;
  bool header_skipped = false;
  while (reader.Next(&fields)) {
    if (rows.empty() && !header_skipped && !LooksNumeric(fields[0])) {
      header_skipped = true;  // one header line without '#'
      continue;
    }
    if (format == TrajectoryFormat::kAuto) {
      format = DetectFormat(reader, fields.size());
      // "t,tx,ty,tz,qx,qy,qz,qw" csv: TUM layout with commas.
      if (format == TrajectoryFormat::kEuroc && fields.size() == 8 &&
          HeaderHasXyzwOrder(ReadHeader(path)))
        format = TrajectoryFormat::kTum;
    }
    if (columns == 0) columns = ExpectedColumns(format);
    if (columns == 0) {  // EuRoC: the first line fixes the column count
      columns = fields.size();
      if (columns != 8 && columns != 11 && columns != 17)
        reader.Fail("EuRoC csv has 8, 11 or 17 columns, found " + std::to_string(columns));
    }
    if (fields.size() != columns)
      reader.Fail("expected " + std::to_string(columns) + " columns (" + ToString(format) +
                  "), found " + std::to_string(fields.size()));
    rows.push_back(ParseRow(reader, fields, format));
  }
  if (rows.empty()) throw InputError(file, 0, "no poses");

  // Stamps.
  TimeUnit unit = options.time_unit;
  if (format == TrajectoryFormat::kKitti) {
    unit = TimeUnit::kSeconds;
    if (!options.kitti_times_file.empty()) {
      ReadKittiTimes(options.kitti_times_file, &rows);
    } else {
      if (!(options.kitti_period_s > 0.0))
        throw InputError(file, 0, "kitti_period_s must be positive");
      const TimeNs period_ns = SecondsToNs(options.kitti_period_s);
      for (size_t i = 0; i < rows.size(); ++i)
        rows[i].pose.t_ns = static_cast<TimeNs>(i) * period_ns;
    }
  }
  if (unit == TimeUnit::kAuto) unit = DetectUnit(rows, format);
  for (Row& r : rows) {
    if (r.time_text.empty()) continue;  // KITTI by frame index
    const auto t = unit == TimeUnit::kNanoseconds ? NanosecondsFromText(r.time_text)
                                                  : SecondsFromText(r.time_text);
    if (!t) throw InputError(file, r.line, "timestamp '" + r.time_text + "' is out of range");
    r.pose.t_ns = *t;
  }

  const std::string producer = GuessProducer(path, format);
  const bool orbslam = producer.starts_with("ORB-SLAM3");
  const DuplicateStamps duplicates =
      options.duplicates != DuplicateStamps::kAuto ? options.duplicates
      : orbslam                                    ? DuplicateStamps::kDrop
                                                   : DuplicateStamps::kError;
  std::vector<std::string> warnings;
  if (!options.require_monotonic)
    std::stable_sort(rows.begin(), rows.end(),
                     [](const Row& a, const Row& b) { return a.pose.t_ns < b.pose.t_ns; });
  if (duplicates == DuplicateStamps::kDrop) {
    // Keep the first pose of each stamp; one warning per run of repeats.
    std::vector<Row> kept;
    kept.reserve(rows.size());
    size_t dropped = 0;
    for (size_t i = 0; i < rows.size();) {
      kept.push_back(std::move(rows[i]));
      const Row& first = kept.back();
      size_t j = i + 1;
      while (j < rows.size() && rows[j].pose.t_ns == first.pose.t_ns) ++j;
      if (j > i + 1) {
        dropped += j - i - 1;
        std::ostringstream w;
        w << file << ": line" << (j - i - 1 > 1 ? "s " : " ") << rows[i + 1].line;
        if (j - i - 1 > 1) w << "-" << rows[j - 1].line;
        w << " repeat" << (j - i - 1 > 1 ? "" : "s") << " the stamp " << FormatSeconds(first.pose.t_ns)
          << " s of line " << first.line << ": " << (j - i - 1) << " pose"
          << (j - i - 1 > 1 ? "s" : "") << " dropped"
          << (orbslam ? " (ORB-SLAM3 writes the frames after its last tracked one with that "
                        "frame's stamp)"
                      : "");
        warnings.push_back(w.str());
      }
      i = j;
    }
    rows = std::move(kept);
    if (warnings.size() > 5) {  // many scattered repeats: one summary line
      const size_t runs = warnings.size();
      warnings.resize(3);
      warnings.push_back(file + ": " + std::to_string(runs - 3) + " more runs of repeated stamps; " +
                         std::to_string(dropped) + " poses dropped in all");
    }
  }

  if (options.require_monotonic) {
    for (size_t i = 1; i < rows.size(); ++i) {
      const Row& a = rows[i - 1];
      const Row& b = rows[i];
      if (b.pose.t_ns > a.pose.t_ns) continue;
      const std::string prev_line = std::to_string(a.line);
      throw InputError(file, b.line,
                       b.pose.t_ns == a.pose.t_ns
                           ? "duplicate timestamp " + FormatSeconds(b.pose.t_ns) +
                                 " s (also at line " + prev_line +
                                 "; read with duplicates = drop to keep the first)"
                           : "timestamp goes backwards: " + FormatSeconds(b.pose.t_ns) +
                                 " s after " + FormatSeconds(a.pose.t_ns) + " s at line " +
                                 prev_line);
    }
  }

  // ORB-SLAM3 starts each map of its atlas at the exact identity.
  std::vector<size_t> map_starts{0};
  std::vector<int64_t> map_lines{rows.front().line};
  if (orbslam) {
    for (size_t i = 1; i < rows.size(); ++i) {
      const SE3& p = rows[i].pose.world_from_body;
      if (p.translation().norm() < 1e-9 && p.quaternion().vec().norm() < 1e-9) {
        map_starts.push_back(i);
        map_lines.push_back(rows[i].line);
      }
    }
    if (map_starts.size() > 1) {
      std::ostringstream w;
      w << file << ": " << map_starts.size()
        << " maps of ORB-SLAM3's atlas (each starts at the identity pose: lines";
      for (int64_t l : map_lines) w << " " << l;
      w << "); each has its own world frame and is evaluated on its own";
      warnings.push_back(w.str());
    }
  }

  Trajectory trajectory;
  trajectory.poses.reserve(rows.size());
  for (Row& r : rows) trajectory.poses.push_back(std::move(r.pose));

  if (info) {
    info->format = format;
    info->time_unit = unit;
    info->producer = producer;
    info->description = Layout(format, columns, options) + ", " + ToString(unit) + ", " +
                        std::to_string(trajectory.size()) + " poses";
    info->warnings = std::move(warnings);
    info->map_starts = std::move(map_starts);
  } else {
    for (const std::string& w : warnings) log::Warn(w);
  }
  return trajectory;
}

// ---------------------------------------------------------------------------------
// Writing

namespace {

void WriteVector(std::ostream& out, const Eigen::Vector3d& v, char sep) {
  out << sep << Num(v.x()) << sep << Num(v.y()) << sep << Num(v.z());
}

void WriteKittiMatrix(std::ostream& out, const SE3& pose, bool leading_space) {
  const Eigen::Matrix<double, 3, 4> M = pose.matrix3x4();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c)
      out << (leading_space || r > 0 || c > 0 ? " " : "") << Num(M(r, c));
}

}  // namespace

void WriteTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format) {
  if (format == TrajectoryFormat::kAuto)
    format = path.extension() == ".csv" ? TrajectoryFormat::kEuroc : TrajectoryFormat::kTum;
  const auto all = [&](auto member) {
    return std::all_of(trajectory.poses.begin(), trajectory.poses.end(),
                       [&](const TrajectoryPose& p) { return (p.*member).has_value(); });
  };
  const bool with_velocity = all(&TrajectoryPose::velocity_in_world);
  const bool with_biases =
      with_velocity && all(&TrajectoryPose::gyro_bias) && all(&TrajectoryPose::accel_bias);

  AtomicFileWriter writer(path);
  std::ostream& out = writer.stream();
  if (format == TrajectoryFormat::kTum) out << "# timestamp tx ty tz qx qy qz qw\n";
  if (format == TrajectoryFormat::kEuroc) {
    out << "#timestamp [ns],p_RS_R_x [m],p_RS_R_y [m],p_RS_R_z [m],q_RS_w [],q_RS_x [],"
           "q_RS_y [],q_RS_z []";
    if (with_velocity) out << ",v_RS_R_x [m s^-1],v_RS_R_y [m s^-1],v_RS_R_z [m s^-1]";
    if (with_biases)
      out << ",b_w_RS_S_x [rad s^-1],b_w_RS_S_y [rad s^-1],b_w_RS_S_z [rad s^-1],"
             "b_a_RS_S_x [m s^-2],b_a_RS_S_y [m s^-2],b_a_RS_S_z [m s^-2]";
    out << "\n";
  }
  for (const TrajectoryPose& p : trajectory.poses) {
    const Eigen::Quaterniond& q = p.world_from_body.quaternion();
    switch (format) {
      case TrajectoryFormat::kTum:
        out << FormatSeconds(p.t_ns);
        WriteVector(out, p.world_from_body.translation(), ' ');
        out << ' ' << Num(q.x()) << ' ' << Num(q.y()) << ' ' << Num(q.z()) << ' ' << Num(q.w());
        break;
      case TrajectoryFormat::kEuroc:
        out << p.t_ns;
        WriteVector(out, p.world_from_body.translation(), ',');
        out << ',' << Num(q.w()) << ',' << Num(q.x()) << ',' << Num(q.y()) << ',' << Num(q.z());
        if (with_velocity) WriteVector(out, *p.velocity_in_world, ',');
        if (with_biases) {
          WriteVector(out, *p.gyro_bias, ',');
          WriteVector(out, *p.accel_bias, ',');
        }
        break;
      case TrajectoryFormat::kKitti:
        WriteKittiMatrix(out, p.world_from_body, false);
        break;
      default:
        out << FormatSeconds(p.t_ns);
        WriteKittiMatrix(out, p.world_from_body, true);
        break;
    }
    out << '\n';
  }
  writer.Commit();
}

}  // namespace inspectmap
