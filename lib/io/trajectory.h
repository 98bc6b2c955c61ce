// Trajectories (timed poses) and their files: TUM, EuRoC csv, KITTI and KITTI with
// times, with the format and the time unit detected from the content.
//
// Formats (one pose per line; blank lines and lines starting with '#' are skipped):
//   kTum         "t tx ty tz qx qy qz qw"       t in seconds (or ns, see below),
//                                               quaternion x-y-z-w (Hamilton).
//   kEuroc       "t,px,py,pz,qw,qx,qy,qz[,vx,vy,vz[,bwx,bwy,bwz,bax,bay,baz]]"
//                EuRoC ASL csv (state_groundtruth_estimate0/data.csv): t in integer
//                ns, quaternion w FIRST, optional velocity in world [m/s], gyro bias
//                [rad/s] and accelerometer bias [m/s^2]; 8, 11 or 17 columns.
//   kKitti       12 numbers: the 3x4 row-major world_from_camera matrix [R | t]; no
//                time (taken from a times.txt or frame index * period).
//   kKittiTimed  13 numbers: time in seconds, then the 12 KITTI numbers.
//
// Format detection (kAuto) looks at the first data line: a comma means EuRoC csv
// (unless it has 8 columns and the header names qx before qw, e.g.
// "#t,tx,ty,tz,qx,qy,qz,qw": TUM layout with commas); otherwise 8 columns = TUM,
// 12 = KITTI, 13 = KITTI-timed. A first line that is not numeric (a header without
// '#') is skipped. Every later line must have the same number of columns.
//
// Time-unit detection (kAuto), in this order:
//   1. if any |timestamp| > 1e12 the unit is nanoseconds (1e12 s would be 31,700
//      years; Unix-epoch ns stamps are ~1.4e18);
//   2. else an EuRoC csv whose stamps are all plain integers is nanoseconds (the
//      format's unit, e.g. simulated data starting at 0);
//   3. else seconds.
// This covers ORB-SLAM3: CameraTrajectory.txt / KeyFrameTrajectory.txt are TUM in
// seconds, while its EuRoC-mode f_*.txt / kf_*.txt are TUM layout with 1e9*t written
// by `fixed << setprecision(6)`, e.g. "1403636580838555648.000000" (or, from other
// writers, plain integers or "1.40364e+18"). Nanosecond text is parsed exactly when
// it is decimal (fraction rounded to the nearest ns); e-notation goes through double.
// A file of relative ns stamps below 1e12 (< 16.7 min) in TUM layout needs an explicit
// TimeUnit::kNanoseconds.
//
// Quaternions are normalised; one whose norm is outside [0.9, 1.1] is rejected. All
// bad input (wrong column count, non-numbers, NaN/Inf, far-from-unit quaternions,
// non-rotation KITTI matrices, non-increasing stamps, no poses) throws InputError
// naming the file and line.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "geometry/se3.h"
#include "util/time.h"

namespace inspectmap {

// One timed pose, optionally with the inertial state of a VIO ground truth.
struct TrajectoryPose {
  TimeNs t_ns = 0;
  SE3 world_from_body;
  std::optional<Eigen::Vector3d> velocity_in_world;  // [m/s]
  std::optional<Eigen::Vector3d> gyro_bias;          // [rad/s]
  std::optional<Eigen::Vector3d> accel_bias;         // [m/s^2]
};

// Poses ordered by time (ReadTrajectory guarantees strictly increasing stamps when
// require_monotonic is set, otherwise sorts them).
class Trajectory {
 public:
  std::vector<TrajectoryPose> poses;

  bool empty() const { return poses.empty(); }
  size_t size() const { return poses.size(); }
  // First / last stamp; require a non-empty trajectory (IM_CHECK).
  TimeNs start_ns() const;
  TimeNs end_ns() const;
  // end - start in seconds (0 for fewer than two poses).
  double duration_s() const;
  // Sum of the distances between consecutive positions [m].
  double path_length_m() const;
  // Pose at t: linear interpolation of the translation and slerp of the rotation
  // between the two bracketing poses; the exact pose at a stored stamp; nullopt
  // outside [start_ns, end_ns] or for an empty trajectory. Requires sorted poses.
  std::optional<SE3> PoseAt(TimeNs t_ns) const;
};

enum class TrajectoryFormat { kAuto, kTum, kEuroc, kKitti, kKittiTimed };
enum class TimeUnit { kAuto, kSeconds, kNanoseconds };
// What to do with a stamp equal to the previous line's: kError (InputError naming both
// lines), kDrop (keep the first pose of each stamp, say in a warning which lines were
// dropped), kAuto = kDrop for ORB-SLAM3's files (it writes the frames after its last
// tracked one with that frame's stamp) and kError for every other file.
enum class DuplicateStamps { kAuto, kError, kDrop };

// "auto", "tum", "euroc", "kitti", "kitti-timed".
std::string ToString(TrajectoryFormat format);
// Inverse of ToString (case-insensitive, "kitti_timed" also accepted); throws
// InputError listing the accepted names.
TrajectoryFormat TrajectoryFormatFromString(std::string_view name);
// "auto", "seconds", "nanoseconds".
std::string ToString(TimeUnit unit);
// Inverse of ToString; also "s" and "ns". Throws InputError otherwise.
TimeUnit TimeUnitFromString(std::string_view name);
// "auto", "error", "drop" and back (InputError on other names).
std::string ToString(DuplicateStamps mode);
DuplicateStamps DuplicateStampsFromString(std::string_view name);

struct TrajectoryReadOptions {
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  // Unit of the time column (ignored for untimed KITTI).
  TimeUnit time_unit = TimeUnit::kAuto;
  // times.txt (one time in seconds per line, the first N used) for untimed KITTI
  // poses; empty = frame index * kitti_period_s.
  std::filesystem::path kitti_times_file;
  double kitti_period_s = 0.1;  // [s], must be > 0
  // Reject non-increasing stamps; when false the poses are stably sorted by time
  // instead. Equal consecutive stamps are handled by `duplicates` either way.
  bool require_monotonic = true;
  DuplicateStamps duplicates = DuplicateStamps::kAuto;
};

// What ReadTrajectory found, for logs and reports.
struct TrajectoryReadInfo {
  TrajectoryFormat format = TrajectoryFormat::kAuto;  // never kAuto after a read
  TimeUnit time_unit = TimeUnit::kAuto;               // never kAuto after a read
  // "" or the program guessed from the file name, e.g. "ORB-SLAM3 CameraTrajectory",
  // "ORB-SLAM3 EuRoC-mode frame trajectory (f_*.txt)", "EuRoC ground truth".
  std::string producer;
  // One line, e.g. "TUM (t tx ty tz qx qy qz qw), seconds, 32 poses".
  std::string description;
  // Lines the reader dropped or split, each one sentence naming the file and lines.
  std::vector<std::string> warnings;
  // Indices into Trajectory::poses where a map of ORB-SLAM3's atlas begins: {0} for one
  // map. ORB-SLAM3 starts every map at the exact identity pose ("0 0 0 -0 -0 -0 1" as
  // written), so an ORB-SLAM3 file (by its name, see producer) whose pose is the identity
  // to 1e-9 after its first line starts a new map there. Each map has its own world
  // frame (and, monocular, its own scale): evaluate them separately. Its f_*.txt and
  // kf_*.txt files hold only the atlas' largest map; CameraTrajectory.txt and
  // KeyFrameTrajectory.txt hold every map.
  std::vector<size_t> map_starts{0};
};

// Reads a trajectory file; throws InputError on any bad input (see the top of this
// file). `info`, when given, receives what was detected.
Trajectory ReadTrajectory(const std::filesystem::path& path,
                          const TrajectoryReadOptions& options = {},
                          TrajectoryReadInfo* info = nullptr);

// Writes `trajectory` atomically in `format` (kAuto = EuRoC for a ".csv" path, TUM
// otherwise) at full precision: TUM/KITTI-timed stamps as seconds with 9 decimals
// (ns exact), EuRoC stamps as integer ns, every other number in the shortest text
// that reads back to the same double. EuRoC gets 17 columns when every pose has
// velocity and both biases, 11 when every pose has velocity, else 8. KITTI drops the
// stamps (keep the times elsewhere). Throws RuntimeError if the file cannot be written.
void WriteTrajectory(const std::filesystem::path& path, const Trajectory& trajectory,
                     TrajectoryFormat format);

}  // namespace inspectmap
