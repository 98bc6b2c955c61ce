// Bad scenarios for the simulator (lib/sim/simulator.h LoadScenario + Simulate), one named
// test per case. A shipped scenario (configs/sim/vicon_room_replay.yaml,
// configs/sim/euroc/V1_01_easy_real_imu.yaml or configs/sim/vicon_room_mav.yaml) is copied
// into a TempDir with its world, shortened (0.5 s, 4 Hz camera) and pointed at a small
// replay trajectory / IMU stream written beside it; it loads and simulates. Then one line
// of it (or one of the replay files) is changed, and LoadScenario, or Simulate for what
// only Simulate reads (the replay files), must throw an InputError whose what() starts
// with "FILE:LINE: " (or "FILE: ") and says what is wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/simulator.h"
#include "support/bad_input.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap::sim {
namespace {

namespace fs = std::filesystem;
using inspectmap::test::ReadText;
using inspectmap::test::WriteText;

fs::path ConfigsDir() { return INSPECTMAP_CONFIGS_DIR; }

// ---- The replay files written beside the scenario -----------------------------

// A gentle 4 s motion at 100 Hz in the vicon room, TUM format, stamps 100.00 .. 103.99 s;
// pose `nan_pose` (line nan_pose + 2) gets x = nan.
std::string ReplayTrajectory(int nan_pose = -1) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(6);
  s << "# timestamp tx ty tz qx qy qz qw\n";
  for (int i = 0; i < 400; ++i) {
    const double t = i * 0.01;
    const double yaw = 0.2 * t;
    s << 100.0 + t << " ";
    if (i == nan_pose)
      s << "nan";
    else
      s << 0.5 * std::sin(0.5 * t);
    s << " " << 0.3 * t << " " << 1.2 << " 0 0 " << std::sin(yaw / 2) << " " << std::cos(yaw / 2)
      << "\n";
  }
  return s.str();
}

// A still IMU at 200 Hz (EuRoC ASL csv) from `from_s` for `span_s` seconds [s]; sample
// `bad_sample` (line bad_sample + 2) is replaced by `bad_line`.
std::string ImuStream(double from_s, double span_s, int bad_sample = -1,
                      const std::string& bad_line = "") {
  std::ostringstream s;
  s << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
       "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  const int n = static_cast<int>(std::lround(span_s * 200));
  for (int i = 0; i < n; ++i) {
    if (i == bad_sample)
      s << bad_line << "\n";
    else
      s << std::llround(from_s * 1e9) + i * 5000000LL << ",0.001,-0.002,0.0005,0.05,-0.1,9.81\n";
  }
  return s.str();
}
const double kImuFrom = 100.0, kImuSpan = 4.0;  // covers the whole replay

// ---- The scenarios ---------------------------------------------------------------

enum class Base { kReplay, kRealImu, kMav };

// Where the copy of each shipped scenario goes, relative to the TempDir (its world
// path, relative to it, then finds TempDir/worlds/vicon_room.yaml).
std::string ScenarioRel(Base b) {
  switch (b) {
    case Base::kReplay:
      return "vicon_room_replay.yaml";
    case Base::kRealImu:
      return "euroc/V1_01_easy_real_imu.yaml";
    case Base::kMav:
      return "vicon_room_mav.yaml";
  }
  return "";
}

// `text` with the line that reads exactly `from` replaced by `to`; throws (a test bug)
// when no line or more than one reads `from`. `*line` receives its 1-based number.
std::string ReplaceLine(const std::string& text, const std::string& from, const std::string& to,
                        int* line = nullptr) {
  std::istringstream in(text);
  std::string out, l;
  int n = 0, found = 0;
  while (std::getline(in, l)) {
    ++n;
    if (l == from) {
      ++found;
      if (line) *line = n;
      out += to + "\n";
    } else {
      out += l + "\n";
    }
  }
  if (found != 1)
    throw std::logic_error("the scenario has " + std::to_string(found) + " lines '" + from + "'");
  return out;
}

// The shipped scenario made small and fast, pointing at TempDir/replay.txt and
// TempDir/imu.csv.
std::string FastScenario(Base b) {
  const fs::path shipped = ConfigsDir() / "sim" / ScenarioRel(b);
  std::string s = ReadText(shipped);
  if (s.empty()) throw std::logic_error("cannot read " + shipped.string());
  switch (b) {
    case Base::kReplay:
      s = ReplaceLine(s, "duration_s: 30", "duration_s: 0.5");
      s = ReplaceLine(s, "  replay_file: ../../../shared/data/euroc/groundtruth/V1_01_easy.txt",
                      "  replay_file: replay.txt");
      s = ReplaceLine(s, "  rate_hz: 20", "  rate_hz: 4");
      break;
    case Base::kRealImu:
      s = ReplaceLine(s, "duration_s: 60", "duration_s: 0.5");
      s = ReplaceLine(s, "  replay_file: ../../../../shared/data/euroc/groundtruth/V1_01_easy.txt",
                      "  replay_file: ../replay.txt");
      s = ReplaceLine(
          s, "  replay_file: ../../../../shared/data/euroc/V1_01_easy_first95/mav0/imu0/data.csv",
          "  replay_file: ../imu.csv");
      s = ReplaceLine(s, "  rate_hz: 20", "  rate_hz: 4");
      break;
    case Base::kMav:
      s += "duration_s: 0.5\n";
      s = ReplaceLine(s, "  rate_hz: 20", "  rate_hz: 4");
      break;
  }
  return s;
}

// What a case changes, in the TempDir holding the fast scenario and its replay files.
struct Change {
  std::string from, to;  // scenario line replaced (empty from: none)
  // Replaces a replay file's content: "replay.txt" or "imu.csv" (empty: none).
  std::string replay_file, replay_content;
};

enum class Stage { kLoad, kSimulate };

struct Case {
  Case(std::string name, Base base, Stage stage, Change change, std::string file, int64_t line,
       std::string phrase)
      : name(std::move(name)),
        base(base),
        stage(stage),
        change(std::move(change)),
        file(std::move(file)),
        line(line),
        phrase(std::move(phrase)) {}
  std::string name;
  Base base;
  Stage stage;    // where the error must come from
  Change change;  // the one change to the valid set-up
  // The file the error must name, relative to the TempDir; "scenario" = the scenario.
  std::string file;
  int64_t line;           // its 1-based line; kEditedLine = the scenario line changed; 0 = none
  std::string phrase;     // what the message must say
};
constexpr int64_t kEditedLine = -1;

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

Change Line(std::string from, std::string to) { return {std::move(from), std::move(to), "", ""}; }
Change File(std::string name, std::string content) {
  return {"", "", std::move(name), std::move(content)};
}

std::vector<Case> Cases() {
  using B = Base;
  using S = Stage;
  const std::string scenario = "scenario";
  std::vector<Case> c;
  // -- replay files that do not exist (read by Simulate, not by LoadScenario) --
  c.emplace_back("ReplayTrajectoryFileMissing", B::kReplay, S::kSimulate,
                 Line("  replay_file: replay.txt", "  replay_file: no_such_trajectory.txt"),
                 "no_such_trajectory.txt", 0, "file does not exist");
  c.emplace_back("ReplayTrajectoryFileMissingRealImuScenario", B::kRealImu, S::kSimulate,
                 Line("  replay_file: ../replay.txt", "  replay_file: ../gone/replay.txt"),
                 "gone/replay.txt", 0, "file does not exist");
  c.emplace_back("ImuReplayFileMissing", B::kRealImu, S::kSimulate,
                 Line("  replay_file: ../imu.csv", "  replay_file: ../no_such_imu.csv"),
                 "no_such_imu.csv", 0, "file does not exist");
  c.emplace_back("ImuReplayFileIsAFolder", B::kRealImu, S::kSimulate,
                 Line("  replay_file: ../imu.csv", "  replay_file: ../euroc"), "euroc", 0,
                 "is a directory, expected a file");
  // -- an IMU replay stream that does not cover the simulated span --
  c.emplace_back("ImuReplayStreamAfterTheSpan", B::kRealImu, S::kSimulate,
                 File("imu.csv", ImuStream(kImuFrom + 50, kImuSpan)), "imu.csv", 0,
                 "the real IMU stream does not cover the simulated time span");
  c.emplace_back("ImuReplayStreamBeforeTheSpan", B::kRealImu, S::kSimulate,
                 File("imu.csv", ImuStream(kImuFrom - 10, 5)), "imu.csv", 0,
                 "the real IMU stream does not cover the simulated time span");
  c.emplace_back("ImuReplayStreamHeaderOnly", B::kRealImu, S::kSimulate,
                 File("imu.csv", ImuStream(kImuFrom, 0)), "imu.csv", 0,
                 "the real IMU stream does not cover the simulated time span");
  c.emplace_back("ImuReplayStreamOneSample", B::kRealImu, S::kSimulate,
                 File("imu.csv", ImuStream(kImuFrom, 0.005)), "imu.csv", 0,
                 "the real IMU stream does not cover the simulated time span");
  c.emplace_back(
      "ImuReplayStreamCoversOnlyTheFirstFifth", B::kRealImu, S::kSimulate,
      File("imu.csv", ImuStream(kImuFrom, 0.1)), "imu.csv", 0,
      "the real IMU stream does not cover the simulated time span");
  c.emplace_back(
      "ImuReplayStreamStartsLate", B::kRealImu, S::kSimulate,
      File("imu.csv", ImuStream(kImuFrom + 0.4, 1)), "imu.csv", 0,
      "the real IMU stream does not cover the simulated time span");
  // -- bad replay files --
  c.emplace_back("ReplayTrajectoryNanPosition", B::kReplay, S::kSimulate,
                 File("replay.txt", ReplayTrajectory(5)), "replay.txt", 7,
                 "column 2: value 'nan' is not finite");
  c.emplace_back("ImuReplayNanGyro", B::kRealImu, S::kSimulate,
                 File("imu.csv", ImuStream(kImuFrom, kImuSpan, 3,
                                           "100015000000,nan,-0.002,0.0005,0.05,-0.1,9.81")),
                 "imu.csv", 5, "column 2: value 'nan' is not finite");
  c.emplace_back("ImuReplayUnsorted", B::kRealImu, S::kSimulate,
                 File("imu.csv", ImuStream(kImuFrom, kImuSpan, 3,
                                           "100001000000,0.001,-0.002,0.0005,0.05,-0.1,9.81")),
                 "imu.csv", 5, "timestamps not sorted");
  c.emplace_back("ReplayWindowAfterTheTrajectory", B::kReplay, S::kSimulate,
                 Line("  replay_start_s: 0", "  replay_start_s: 10"), "replay.txt", 0,
                 "replay window holds fewer than 10 poses");
  // -- NaN / Inf numbers in the scenario (LoadScenario) --
  c.emplace_back("NanIntrinsic", B::kReplay, S::kLoad,
                 Line("  intrinsics: [458.654, 457.296, 367.215, 248.375]",
                      "  intrinsics: [458.654, .nan, 367.215, 248.375]"),
                 scenario, kEditedLine, "option 'camera.intrinsics' holds a non-finite number");
  c.emplace_back("InfIntrinsicRealImuScenario", B::kRealImu, S::kLoad,
                 Line("  intrinsics: [458.654, 457.296, 367.215, 248.375]",
                      "  intrinsics: [458.654, 457.296, 367.215, -.inf]"),
                 scenario, kEditedLine, "option 'camera.intrinsics' holds a non-finite number");
  c.emplace_back("NanDistortion", B::kReplay, S::kLoad,
                 Line("  distortion: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]",
                      "  distortion: [-0.28340811, .NaN, 0.00019359, 1.76187114e-05]"),
                 scenario, kEditedLine, "option 'camera.distortion' holds a non-finite number");
  c.emplace_back("NanReplayOffset", B::kReplay, S::kLoad,
                 Line("  replay_offset: [0, 0, 0]", "  replay_offset: [0, .nan, 0]"), scenario,
                 kEditedLine, "option 'trajectory.replay_offset' holds a non-finite number");
  c.emplace_back(
      "NanBodyFromCamera", B::kReplay, S::kLoad,
      Line("                     0.999557249008, 0.0149672133247, 0.025715529948, "
           "-0.064676986768,",
           "                     0.999557249008, .nan, 0.025715529948, -0.064676986768,"),
      scenario, kEditedLine, "option 'camera.body_from_camera' holds a non-finite number");
  c.emplace_back("InfImuNoise", B::kRealImu, S::kLoad,
                 Line("    gyro_noise_density: 1.6968e-04", "    gyro_noise_density: .inf"),
                 scenario, kEditedLine, "option 'imu.noise.gyro_noise_density' must be finite");
  c.emplace_back("NanReplayStart", B::kReplay, S::kLoad,
                 Line("  replay_start_s: 0", "  replay_start_s: .nan"), scenario, kEditedLine,
                 "option 'trajectory.replay_start_s' must be finite");
  c.emplace_back("NanWaypoint", B::kMav, S::kLoad,
                 Line("  waypoints: [-2, -2, 1.2, 45,   0, -2.5, 1.5, 60,   2, -1.5, 1.8, 120,   "
                      "2.2, 1, 1.5, 180,",
                      "  waypoints: [-2, -2, 1.2, 45,   0, -2.5, .nan, 60,   2, -1.5, 1.8, 120,   "
                      "2.2, 1, 1.5, 180,"),
                 scenario, kEditedLine, "option 'trajectory.waypoints' holds a non-finite number");
  c.emplace_back("InfWaypointOnContinuationLine", B::kMav, S::kLoad,
                 Line("              0.5, 2.2, 1.2, 240,  -2, 1.5, 1.6, 300,  -2.5, -0.5, 2.0, "
                      "360,  -2, -2, 1.2, 405]",
                      "              0.5, 2.2, 1.2, 240,  -2, 1.5, 1.6, 300,  -2.5, -0.5, 2.0, "
                      "360,  -2, -2, .inf, 405]"),
                 scenario, kEditedLine, "option 'trajectory.waypoints' holds a non-finite number");
  c.emplace_back("NanSpeed", B::kMav, S::kLoad, Line("  speed_m_s: 1.0", "  speed_m_s: .nan"),
                 scenario, kEditedLine, "option 'trajectory.speed_m_s' must be finite");
  return c;
}

class ScenarioBadInput : public ::testing::TestWithParam<Case> {};

TEST_P(ScenarioBadInput, ThrowsInputErrorNamingFileLineAndProblem) {
  const Case& c = GetParam();
  inspectmap::test::TempDir dir;
  // The shipped world beside the copied scenarios, and the replay files.
  fs::create_directories(dir / "worlds");
  fs::copy_file(ConfigsDir() / "sim" / "worlds" / "vicon_room.yaml",
                dir / "worlds" / "vicon_room.yaml");
  WriteText(dir / "replay.txt", ReplayTrajectory());
  WriteText(dir / "imu.csv", ImuStream(kImuFrom, kImuSpan));
  const fs::path path = dir / ScenarioRel(c.base);
  const std::string valid = FastScenario(c.base);
  WriteText(path, valid);
  // The valid set-up loads (and simulates, when the error must come from Simulate).
  const auto load = [&](const fs::path& out) {
    const ScenarioOptions o = LoadScenario(path);
    if (c.stage == Stage::kSimulate) Simulate(o, out);
  };
  ASSERT_NO_THROW(load(dir / "valid_run")) << "the valid " << ScenarioRel(c.base);

  int edited_line = 0;
  if (!c.change.from.empty())
    WriteText(path, ReplaceLine(valid, c.change.from, c.change.to, &edited_line));
  if (!c.change.replay_file.empty()) WriteText(dir / c.change.replay_file, c.change.replay_content);
  const std::string file =
      c.file == "scenario" ? path.string() : (dir / c.file).lexically_normal().string();
  const int64_t line = c.line == kEditedLine ? edited_line : c.line;
  test::ExpectInputError([&] { load(dir / "run"); }, file, line, c.phrase, dir.path());
  // A scenario error comes from LoadScenario itself, before anything is simulated.
  if (c.stage == Stage::kLoad) {
    EXPECT_FALSE(fs::exists(dir / "run"));
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ScenarioBadInput, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return info.param.name;
                         });

}  // namespace
}  // namespace inspectmap::sim
