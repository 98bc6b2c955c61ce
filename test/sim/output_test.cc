// Simulated runs read back through OpenDataset in every layout, and are deterministic.
#include <gtest/gtest.h>

#include <map>

#include "io/dataset.h"
#include "io/trajectory.h"
#include <algorithm>
#include "sim/motion.h"
#include "sim/simulator.h"
#include "sim_test_util.h"
#include "support/test_support.h"

namespace inspectmap::sim {
namespace {

namespace fs = std::filesystem;
using inspectmap::test::TempDir;

double PoseError(const SE3& a, const SE3& b) {
  return (a.translation() - b.translation()).norm() +
         (a.rotation().inverse() * b.rotation()).angle();
}

class RoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(RoundTrip, SamePosesIntrinsicsAndCounts) {
  const std::string format = GetParam();
  TempDir dir;
  ScenarioOptions o = test::SmallScenario(format, 2.0);
  o.depth.enabled = format == "tum" || format == "inspection";
  o.wheel.enabled = format == "inspection";
  if (format == "euroc") {
    o.camera.model = "radtan";
    o.camera.distortion = {-0.28, 0.07, 0.0002, 0.00002};
  }
  const SimulationReport report = Simulate(o, dir.path());
  DatasetOptions dopt;
  if (format == "tum") dopt.calibration = (dir / "calibration.yaml").string();
  if (format == "kitti") dopt.ground_truth = (dir / "poses.txt").string();
  const auto ds = OpenDataset(dir.path(), dopt);
  EXPECT_EQ(ToString(ds->type()), format);
  EXPECT_TRUE(ds->warnings().empty());
  const SensorRig rig = MakeSimRig(o);
  const size_t ncam = format == "tum" ? 1 : 2;
  ASSERT_EQ(ds->cameras().size(), ncam);
  EXPECT_EQ(report.frames, 11);
  for (size_t c = 0; c < ncam; ++c) {
    EXPECT_EQ(static_cast<int64_t>(ds->cameras()[c].records.size()), report.frames);
    EXPECT_EQ(ds->cameras()[c].MissingCount(), 0u);
    const CameraModel& a = *ds->rig().cameras[c].camera;
    const CameraModel& b = *rig.cameras[c].camera;
    EXPECT_EQ(a.Summary(), b.Summary());
    EXPECT_EQ(a.distortion(), b.distortion());
    if (format != "tum") {
      // KITTI: body = cam0.
      const SE3 expected = format == "kitti" ? rig.cameras[0].body_from_camera.inverse() *
                                                   rig.cameras[c].body_from_camera
                                             : rig.cameras[c].body_from_camera;
      EXPECT_LT(PoseError(ds->rig().cameras[c].body_from_camera, expected), 1e-12);
    }
  }
  if (format == "euroc" || format == "inspection") {
    EXPECT_EQ(static_cast<int64_t>(ds->imu().size()), report.imu_samples);
  }
  if (format == "inspection") {
    EXPECT_EQ(static_cast<int64_t>(ds->wheel().size()), report.wheel_samples);
    EXPECT_EQ(ds->wheel().size(), 201u);
  }
  if (o.depth.enabled) {
    ASSERT_TRUE(ds->depth());
    EXPECT_EQ(static_cast<int64_t>(ds->depth()->records.size()), report.frames);
    EXPECT_EQ(ds->AssociateRgbd(0.001).size(), static_cast<size_t>(report.frames));
  }
  // Ground truth: the body (EuRoC, inspection), cam0 (TUM), cam0 from the first cam0 (KITTI).
  ASSERT_TRUE(ds->ground_truth());
  const Trajectory& gt = *ds->ground_truth();
  const auto motion = MakeMotion(o.trajectory, o.duration_s, static_cast<uint64_t>(o.seed));
  const SE3 cam0 = rig.cameras[0].body_from_camera;
  const SE3 first = motion->At(0).world_from_body * cam0;
  EXPECT_EQ(gt.size(), format == "kitti" ? static_cast<size_t>(report.frames) : 401u);
  double max_err = 0;
  for (const TrajectoryPose& p : gt.poses) {
    // KITTI times.txt is relative to the first frame.
    const TimeNs t0 = format == "kitti" ? 0 : o.start_time_ns;
    const SE3 body = motion->At(static_cast<double>(p.t_ns - t0) * 1e-9).world_from_body;
    const SE3 expected = format == "tum"     ? body * cam0
                         : format == "kitti" ? first.inverse() * body * cam0
                                             : body;
    max_err = std::max(max_err, PoseError(p.world_from_body, expected));
  }
  EXPECT_LT(max_err, 1e-9);
  EXPECT_TRUE(fs::is_regular_file(dir / "config.yaml"));
  // The saved effective scenario reproduces the run.
  TempDir again;
  Simulate(LoadScenario(dir / "config.yaml"), again.path());
  EXPECT_EQ(test::ReadBytes(dir / "config.yaml"), test::ReadBytes(again / "config.yaml"));
}

INSTANTIATE_TEST_SUITE_P(Formats, RoundTrip,
                         ::testing::Values("euroc", "inspection", "tum", "kitti"));

std::map<std::string, std::string> AllFiles(const fs::path& root) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out[fs::relative(e.path(), root).string()] = test::ReadBytes(e.path());
  return out;
}

TEST(Determinism, SameSeedSameBytesOtherSeedOtherNoise) {
  TempDir dir;
  ScenarioOptions o = test::SmallScenario("inspection", 1.0);
  o.depth.enabled = true;
  o.wheel.enabled = true;
  o.trajectory.profile = "handheld";
  Simulate(o, dir / "a");
  Simulate(o, dir / "b");
  o.seed = 2;
  Simulate(o, dir / "c");
  const auto a = AllFiles(dir / "a"), b = AllFiles(dir / "b"), c = AllFiles(dir / "c");
  ASSERT_GT(a.size(), 20u);
  EXPECT_TRUE(a == b);
  ASSERT_EQ(a.size(), c.size());
  const std::string img = "mav0/cam0/data/1600000000000000000.png";
  ASSERT_TRUE(a.count(img));
  EXPECT_NE(a.at(img), c.at(img));
  EXPECT_NE(a.at("mav0/imu0/data.csv"), c.at("mav0/imu0/data.csv"));
  EXPECT_NE(a.at("mav0/wheel0/data.csv"), c.at("mav0/wheel0/data.csv"));
  EXPECT_NE(a.at("mav0/depth0/data/1600000000000000000.png"),
            c.at("mav0/depth0/data/1600000000000000000.png"));
  // The seed also moves the hand-held wobble, hence the ground truth.
  EXPECT_NE(a.at("mav0/state_groundtruth_estimate0/data.csv"),
            c.at("mav0/state_groundtruth_estimate0/data.csv"));
}

// TUM holds cam0 only: with a stereo rig the colour images are cam0's (registered
// with the depth), byte-identical to a mono run, and a whole run is written
// identically while images are encoded in the background.
TEST(Determinism, TumColourIsCam0WithStereoRig) {
  TempDir dir;
  ScenarioOptions o = test::SmallScenario("tum", 1.0);
  o.depth.enabled = true;
  o.camera.stereo = true;
  Simulate(o, dir / "stereo");
  o.camera.stereo = false;
  Simulate(o, dir / "mono");
  const auto stereo = AllFiles(dir / "stereo"), mono = AllFiles(dir / "mono");
  int images = 0;
  for (const auto& [name, bytes] : mono) {
    if (name.rfind("rgb/", 0) != 0 && name.rfind("depth/", 0) != 0) continue;
    ASSERT_TRUE(stereo.count(name)) << name;
    EXPECT_EQ(stereo.at(name), bytes) << name;
    ++images;
  }
  EXPECT_EQ(images, 2 * 6);  // 1 s at 5 Hz, both ends: 6 colour + 6 depth
}

TEST(Scenario, ShippedScenariosLoadAndCheck) {
  for (const char* name : {"corridor_robot", "vicon_room_mav", "vicon_room_replay", "machine_hall_mav",
                           "office_desk_handheld", "office_desk_revisit", "corridor_robot_revisit"}) {
    const ScenarioOptions o =
        LoadScenario(test::ConfigsDir() / "sim" / (std::string(name) + ".yaml"));
    EXPECT_NO_THROW(o.Check()) << name;
    EXPECT_TRUE(fs::is_regular_file(o.world)) << name;
  }
}

// A world edit moves one primitive: the images change where it is seen, the ground truth
// does not; a primitive that does not exist and a malformed list are refused.
TEST(Scenario, WorldMovesEditTheWorld) {
  TempDir dir;
  ScenarioOptions o = test::SmallScenario("tum", 0.4);
  Simulate(o, dir / "a");
  o.world_moves = {1, 0.5, 0.0, 0.0};  // the second primitive of the vicon room
  Simulate(o, dir / "b");
  const auto a = AllFiles(dir / "a"), b = AllFiles(dir / "b");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.at("groundtruth.txt"), b.at("groundtruth.txt"));
  int changed = 0;
  for (const auto& [name, bytes] : a)
    if (name.rfind("rgb/", 0) == 0) changed += bytes != b.at(name);
  EXPECT_GT(changed, 0);
  EXPECT_NE(b.at("config.yaml").find("world_moves"), std::string::npos);
  o.world_moves = {100000, 0, 0, 0};
  EXPECT_THROW(Simulate(o, dir / "c"), InputError);
  o.world_moves = {1, 0, 0};
  EXPECT_THROW(o.Check(), InputError);
  o.world_moves = {1.5, 0, 0, 0};
  EXPECT_THROW(o.Check(), InputError);
}

TEST(Scenario, EurocReplayScenariosLoadAndCheck) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(test::ConfigsDir() / "sim" / "euroc")) {
    const ScenarioOptions o = LoadScenario(e.path());
    EXPECT_NO_THROW(o.Check()) << e.path();
    EXPECT_TRUE(fs::is_regular_file(o.world)) << e.path();
    EXPECT_EQ(o.trajectory.profile, "replay") << e.path();
    ++n;
  }
  EXPECT_EQ(n, 18);  // 11 synthetic-IMU + 7 real-IMU scenarios
}

// imu.replay_file: the REAL V1_01 IMU samples over the replayed motion, mapped so that
// the ground truth's first stamp falls on t = 0; only for replay trajectories.
TEST(Scenario, RealImuStreamReplacesTheSyntheticOne) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95/mav0/imu0/data.csv");
  TempDir dir;
  ScenarioOptions o = LoadScenario(test::ConfigsDir() / "sim" / "euroc" / "V1_01_easy_real_imu.yaml");
  o.trajectory.replay_file = (::inspectmap::test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
  o.imu.replay_file = (::inspectmap::test::SharedDataDir() / "euroc/V1_01_easy_first95/mav0/imu0/data.csv").string();
  o.duration_s = 0.5;
  o.camera.rate_hz = 4;
  const SimulationReport r = Simulate(o, dir / "run");
  EXPECT_NEAR(static_cast<double>(r.imu_samples), 100, 1);  // 0.5 s at 200 Hz
  const auto ds = OpenDataset(dir / "run");
  // The real first-sample values appear at the mapped stamps.
  const auto real = OpenDataset(::inspectmap::test::SharedDataDir() / "euroc/V1_01_easy_first95")->imu();
  const TimeNs gt0 = ReadTrajectory(o.trajectory.replay_file).start_ns();
  const ImuSample& s = ds->imu().front();
  auto it = std::find_if(real.begin(), real.end(),
                         [&](const ImuSample& m) { return m.t_ns - gt0 + o.start_time_ns == s.t_ns; });
  ASSERT_NE(it, real.end());
  EXPECT_EQ(it->accel_m_s2, s.accel_m_s2);
  EXPECT_FALSE(ds->ground_truth()->poses.front().accel_bias.has_value());
  // Not for a synthetic motion.
  o.trajectory.profile = "mav";
  EXPECT_THROW(o.Check(), InputError);
}

TEST(Scenario, UnknownKeyIsAnError) {
  TempDir dir;
  inspectmap::test::WriteText(dir / "s.yaml", "world: w.yaml\ncamera:\n  widht: 3\n");
  try {
    LoadScenario(dir / "s.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
  }
}

}  // namespace
}  // namespace inspectmap::sim
