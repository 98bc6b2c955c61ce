// Bad trajectory files (lib/io/trajectory.h ReadTrajectory), one named test per case:
// a small valid file of each format (EuRoC csv, KITTI, KITTI-timed, TUM) reads, then one
// line is edited (or the file emptied), and ReadTrajectory must throw an InputError whose
// what() starts with "FILE:LINE: " (or "FILE: ") and says what is wrong.
// (The TUM-format errors are covered by test/io/trajectory_test.cc.)
#include <gtest/gtest.h>

#include <filesystem>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "io/trajectory.h"
#include "support/bad_input.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

// ---- Valid files (line numbers matter: cases edit single lines) -----------------

const char* kEuroc =
    "#timestamp [ns],p_x [m],p_y [m],p_z [m],q_w [],q_x [],q_y [],q_z []\n"  // 1
    "1000000000,0,0,0,1,0,0,0\n"                                             // 2
    "1050000000,0.1,0,0,1,0,0,0\n"                                           // 3
    "1100000000,0.2,0.1,0,1,0,0,0\n";                                        // 4

// EuRoC ground truth with velocity and biases (17 columns).
const char* kEuroc17 =
    "#timestamp,px,py,pz,qw,qx,qy,qz,vx,vy,vz,bwx,bwy,bwz,bax,bay,baz\n"  // 1
    "1000000000,0,0,0,1,0,0,0,1,0,0,0.001,0,0,0.01,0,0\n"                 // 2
    "1050000000,0.05,0,0,1,0,0,0,1,0,0,0.001,0,0,0.01,0,0\n";             // 3

const char* kKitti =
    "1 0 0 0 0 1 0 0 0 0 1 0\n"       // 1
    "1 0 0 0.5 0 1 0 0 0 0 1 0\n"     // 2
    "1 0 0 1.0 0 1 0 0.1 0 0 1 0\n";  // 3

const char* kKittiTimed =
    "0.0 1 0 0 0 0 1 0 0 0 0 1 0\n"     // 1
    "0.1 1 0 0 0.5 0 1 0 0 0 0 1 0\n"   // 2
    "0.2 1 0 0 1.0 0 1 0 0 0 0 1 0\n";  // 3

const char* kTum =
    "# timestamp tx ty tz qx qy qz qw\n"  // 1
    "1.0 0 0 0 0 0 0 1\n"                 // 2
    "1.1 0.1 0 0 0 0 0 1\n";              // 3

// times.txt beside the KITTI poses (one time [s] per line).
const char* kTimes = "0.0\n0.1\n0.2\n";

enum class Kind { kEuroc, kEuroc17, kKitti, kKittiTimed, kTum, kKittiWithTimes };

std::string BaseOf(Kind k) {
  switch (k) {
    case Kind::kEuroc:
      return kEuroc;
    case Kind::kEuroc17:
      return kEuroc17;
    case Kind::kKitti:
    case Kind::kKittiWithTimes:
      return kKitti;
    case Kind::kKittiTimed:
      return kKittiTimed;
    case Kind::kTum:
      return kTum;
  }
  return "";
}

// The base text `base` with 1-based line `line` replaced by `text`.
std::string EditText(const std::string& base, int line, const std::string& text) {
  std::istringstream in(base);
  std::string out, l;
  int n = 0;
  while (std::getline(in, l)) out += (++n == line ? text : l) + "\n";
  return out;
}
std::string Edit(Kind k, int line, const std::string& text) {
  return EditText(BaseOf(k), line, text);
}

struct Case {
  Case(std::string name, Kind kind, TrajectoryFormat format, std::string content, int64_t line,
       std::string phrase, std::optional<std::string> times = {})
      : name(std::move(name)),
        kind(kind),
        format(format),
        content(std::move(content)),
        line(line),
        phrase(std::move(phrase)),
        times(std::move(times)) {}
  std::string name;
  Kind kind;
  TrajectoryFormat format;  // the format the reader is told (kAuto: detected)
  std::string content;      // the bad poses file
  int64_t line;             // 1-based line of the error (0 = not line-specific)
  std::string phrase;       // what the message must say
  // kKittiWithTimes: the bad times.txt (the poses stay valid); the error must name it.
  std::optional<std::string> times;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> Cases() {
  using K = Kind;
  using F = TrajectoryFormat;
  std::vector<Case> c;
  // -- EuRoC csv: NaN / Inf --
  c.emplace_back("EurocNanPosition", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 3, "1050000000,nan,0,0,1,0,0,0"), 3,
                 "column 2: value 'nan' is not finite (NaN or Inf)");
  c.emplace_back("EurocInfPosition", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 4, "1100000000,0.2,0.1,inf,1,0,0,0"), 4,
                 "column 4: value 'inf' is not finite (NaN or Inf)");
  c.emplace_back("EurocMinusInfQuaternion", K::kEuroc, F::kEuroc,
                 Edit(K::kEuroc, 2, "1000000000,0,0,0,-inf,0,0,0"), 2,
                 "column 5: value '-inf' is not finite (NaN or Inf)");
  c.emplace_back("EurocNanQuaternion", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 3, "1050000000,0.1,0,0,1,NaN,0,0"), 3,
                 "column 6: value 'NaN' is not finite (NaN or Inf)");
  c.emplace_back("EurocNanStamp", K::kEuroc, F::kAuto, Edit(K::kEuroc, 3, "nan,0.1,0,0,1,0,0,0"), 3,
                 "column 1: value 'nan' is not finite (NaN or Inf)");
  c.emplace_back("EurocNanVelocity", K::kEuroc17, F::kAuto,
                 Edit(K::kEuroc17, 3, "1050000000,0.05,0,0,1,0,0,0,nan,0,0,0.001,0,0,0.01,0,0"), 3,
                 "column 9: value 'nan' is not finite (NaN or Inf)");
  c.emplace_back("EurocInfAccelBias", K::kEuroc17, F::kAuto,
                 Edit(K::kEuroc17, 2, "1000000000,0,0,0,1,0,0,0,1,0,0,0.001,0,0,0.01,0,inf"), 2,
                 "column 17: value 'inf' is not finite (NaN or Inf)");
  // -- EuRoC csv: order of the stamps --
  c.emplace_back("EurocUnsorted", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 4, "1020000000,0.2,0.1,0,1,0,0,0"), 4,
                 "timestamp goes backwards: 1.020000000 s after 1.050000000 s at line 3");
  c.emplace_back("EurocUnsortedFirstTwo", K::kEuroc, F::kEuroc,
                 Edit(K::kEuroc, 2, "1060000000,0,0,0,1,0,0,0"), 3,
                 "timestamp goes backwards: 1.050000000 s after 1.060000000 s at line 2");
  c.emplace_back("EurocDuplicateStamp", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 4, "1050000000,0.2,0.1,0,1,0,0,0"), 4,
                 "duplicate timestamp 1.050000000 s (also at line 3; read with duplicates = drop");
  c.emplace_back("EurocDuplicateStampWithVelocity", K::kEuroc17, F::kAuto,
                 Edit(K::kEuroc17, 3, "1000000000,0.05,0,0,1,0,0,0,1,0,0,0.001,0,0,0.01,0,0"), 3,
                 "duplicate timestamp 1.000000000 s (also at line 2; read with duplicates = drop");
  // -- EuRoC csv: quaternions (norms outside [0.9, 1.1] are rejected) --
  c.emplace_back("EurocZeroQuaternion", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 3, "1050000000,0.1,0,0,0,0,0,0"), 3,
                 "quaternion norm 0.000000 is far from 1");
  c.emplace_back("EurocNonUnitQuaternion", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 2, "1000000000,0,0,0,2,0,0,0"), 2,
                 "quaternion norm 2.000000 is far from 1");
  c.emplace_back("EurocQuaternionNormJustBelowLimit", K::kEuroc, F::kAuto,
                 Edit(K::kEuroc, 4, "1100000000,0.2,0.1,0,0.89,0,0,0"), 4,
                 "quaternion norm 0.890000 is far from 1");
  // -- empty files, each format --
  c.emplace_back("EurocEmptyFile", K::kEuroc, F::kEuroc, "", 0, "no poses");
  c.emplace_back("EurocHeaderOnly", K::kEuroc, F::kAuto,
                 std::string(kEuroc).substr(0, std::string(kEuroc).find('\n') + 1), 0, "no poses");
  c.emplace_back("KittiEmptyFile", K::kKitti, F::kKitti, "", 0, "no poses");
  c.emplace_back("KittiTimedEmptyFile", K::kKittiTimed, F::kKittiTimed, "", 0, "no poses");
  c.emplace_back("TumEmptyFile", K::kTum, F::kTum, "", 0, "no poses");
  c.emplace_back("AutoEmptyFile", K::kTum, F::kAuto, "", 0, "no poses");
  c.emplace_back("AutoBlankLinesOnly", K::kKitti, F::kAuto, "\n\n   \n", 0, "no poses");
  // -- KITTI (12 columns): NaN / Inf and the rotation check --
  c.emplace_back("KittiNanRotation", K::kKitti, F::kAuto,
                 Edit(K::kKitti, 2, "nan 0 0 0.5 0 1 0 0 0 0 1 0"), 2,
                 "column 1: value 'nan' is not finite (NaN or Inf)");
  c.emplace_back("KittiNanTranslation", K::kKitti, F::kKitti,
                 Edit(K::kKitti, 3, "1 0 0 nan 0 1 0 0.1 0 0 1 0"), 3,
                 "column 4: value 'nan' is not finite (NaN or Inf)");
  c.emplace_back("KittiInfLastColumn", K::kKitti, F::kAuto,
                 Edit(K::kKitti, 1, "1 0 0 0 0 1 0 0 0 0 1 -inf"), 1,
                 "column 12: value '-inf' is not finite (NaN or Inf)");
  c.emplace_back("KittiZeroRotation", K::kKitti, F::kAuto,
                 Edit(K::kKitti, 2, "0 0 0 0.5 0 0 0 0 0 0 0 0"), 2,
                 "the 3x3 part is not a rotation matrix (|R^T R - I| = 1.000000)");
  c.emplace_back("KittiReflection", K::kKitti, F::kAuto,
                 Edit(K::kKitti, 3, "1 0 0 1.0 0 1 0 0.1 0 0 -1 0"), 3,
                 "the 3x3 part is not a rotation matrix (|R^T R - I| = 0.000000)");
  // -- KITTI-timed (13 columns) --
  c.emplace_back("KittiTimedNanStamp", K::kKittiTimed, F::kAuto,
                 Edit(K::kKittiTimed, 2, "nan 1 0 0 0.5 0 1 0 0 0 0 1 0"), 2,
                 "column 1: value 'nan' is not finite (NaN or Inf)");
  c.emplace_back("KittiTimedNanMatrix", K::kKittiTimed, F::kKittiTimed,
                 Edit(K::kKittiTimed, 3, "0.2 1 0 0 1.0 0 1 0 0 0 0 nan 0"), 3,
                 "column 12: value 'nan' is not finite (NaN or Inf)");
  c.emplace_back("KittiTimedUnsorted", K::kKittiTimed, F::kAuto,
                 Edit(K::kKittiTimed, 3, "0.05 1 0 0 1.0 0 1 0 0 0 0 1 0"), 3,
                 "timestamp goes backwards: 0.050000000 s after 0.100000000 s at line 2");
  // -- KITTI with a times.txt: the error must name times.txt --
  c.emplace_back("KittiTimesFileNan", K::kKittiWithTimes, F::kKitti, kKitti, 2,
                 "column 1: value 'nan' is not finite (NaN or Inf)",
                 EditText(kTimes, 2, "nan"));
  c.emplace_back("KittiTimesFileEmpty", K::kKittiWithTimes, F::kKitti, kKitti, 0,
                 "has 0 times but the poses file has 3 poses", std::string());
  c.emplace_back("KittiTimesFileUnsorted", K::kKittiWithTimes, F::kKitti, kKitti, 3,
                 "timestamp goes backwards",
                 EditText(kTimes, 3, "0.05"));
  c.emplace_back("KittiTimesFileDuplicate", K::kKittiWithTimes, F::kKitti, kKitti, 2,
                 "duplicate timestamp",
                 EditText(kTimes, 2, "0.0"));
  return c;
}

class TrajectoryFileBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(TrajectoryFileBadInput, ThrowsInputErrorNamingFileLineAndProblem) {
  const Case& c = GetParam();
  test::TempDir dir;
  const fs::path path =
      dir / (c.kind == Kind::kEuroc || c.kind == Kind::kEuroc17 ? "data.csv" : "poses.txt");
  TrajectoryReadOptions options;
  options.format = c.format;
  if (c.kind == Kind::kKittiWithTimes) {
    options.kitti_times_file = dir / "times.txt";
    test::WriteText(options.kitti_times_file, kTimes);
  }
  // The unedited file reads: the error below comes from the one edit.
  test::WriteText(path, BaseOf(c.kind));
  ASSERT_NO_THROW(ReadTrajectory(path, options)) << "the valid file";
  test::WriteText(path, c.content);
  if (c.times) test::WriteText(options.kitti_times_file, *c.times);
  const std::string file = c.times ? options.kitti_times_file.string() : path.string();
  test::ExpectInputError([&] { ReadTrajectory(path, options); }, file, c.line, c.phrase, dir.path());
}

INSTANTIATE_TEST_SUITE_P(Trajectories, TrajectoryFileBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

// Not an error: a quaternion norm inside [0.9, 1.1] is normalised, and out-of-order
// stamps are sorted when require_monotonic is off.
TEST(TrajectoryFileTolerated, NearUnitQuaternionAndSortingOnRequest) {
  test::TempDir dir;
  test::WriteText(dir / "q.csv", Edit(Kind::kEuroc, 3, "1050000000,0.1,0,0,1.09,0,0,0"));
  const Trajectory t = ReadTrajectory(dir / "q.csv");
  ASSERT_EQ(t.size(), 3u);
  EXPECT_NEAR(t.poses[1].world_from_body.quaternion().norm(), 1.0, 1e-12);
  test::WriteText(dir / "u.csv", Edit(Kind::kEuroc, 4, "1020000000,0.2,0.1,0,1,0,0,0"));
  TrajectoryReadOptions options;
  options.require_monotonic = false;
  const Trajectory u = ReadTrajectory(dir / "u.csv", options);
  ASSERT_EQ(u.size(), 3u);
  EXPECT_EQ(u.poses[1].t_ns, 1020000000);
  EXPECT_EQ(u.poses[2].t_ns, 1050000000);
}

}  // namespace
}  // namespace inspectmap
