// The visual-wheel system (seed 3, W-VSLAM) on a short simulated corridor run (exact
// ground truth; the simulated wheels have radius and baseline errors and slip): accuracy
// against the camera alone, wheel-only bridging of a blackout, metric monocular scale,
// the calibration estimate, and the bad inputs of the wheel stream.
#include "slam/slam_run.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "baselines/wheel_odometry.h"
#include "eval/evaluate.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "sim/simulator.h"
#include "slam/saved_run_wheels.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(INSPECTMAP_SOURCE_DIR); }

double Ate(const Trajectory& ref, const SlamRunResult& r, const std::string& align = "se3") {
  EvalOptions eo;
  eo.align = align;
  return Evaluate(ref, ToTrajectory(r.trajectory), eo).ate_trans_m.rmse;
}

bool Logged(const SlamRunResult& r, const std::string& what) {
  for (const std::string& l : r.log)
    if (l.find(what) != std::string::npos) return true;
  return false;
}

// 12.5 s of the corridor robot at 10 Hz: 1 s still, 3 m ahead, a 180 deg turn in place,
// 1.3 m back (4.25 m driven). Rendered once.
class SimulatedCorridor : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/corridor_robot.yaml");
    o.trajectory.drive = {0, 0, 1, 0.5, 0, 6, 0, 45, 4, 0.5, 0, 6, 0, 0, 0.5};
    o.duration_s = 12.5;
    o.camera.rate_hz = 10;
    sim::Simulate(o, dir_->path() / "run");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static fs::path Run() { return dir_->path() / "run"; }
  fs::path Copy(const std::string& name) const {
    const fs::path out = tmp_.path() / name;
    fs::copy(Run(), out, fs::copy_options::recursive);
    return out;
  }
  static std::vector<fs::path> Images(const fs::path& run, const std::string& stream) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(run / "mav0" / stream / "data")) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    return files;
  }
  static SlamRunResult Track(const fs::path& run, const std::string& system) {
    const auto ds = OpenDataset(run);
    const bool wheels = IsWheelSystem(system);
    const DepthSource source = ResolveSystem(*ds, system);
    return RunSlam(*ds, SlamRunOptions::ForSystem(source, wheels));
  }
  static Trajectory GroundTruth() {
    TrajectoryReadOptions ro;
    ro.format = TrajectoryFormat::kEuroc;
    return ReadTrajectory(Run() / "mav0/state_groundtruth_estimate0/data.csv", ro);
  }

  static test::TempDir* dir_;
  test::TempDir tmp_;
};
test::TempDir* SimulatedCorridor::dir_ = nullptr;

TEST_F(SimulatedCorridor, WheelsLowerTheRgbdError) {
  const SlamRunResult visual = Track(Run(), "rgbd");
  const SlamRunResult fused = Track(Run(), "wheel-rgbd");
  EXPECT_EQ(fused.system_name, "wheel-rgbd");
  EXPECT_EQ(fused.tracked, static_cast<int64_t>(fused.frames.size()));
  EXPECT_EQ(fused.lost, 0);
  ASSERT_TRUE(fused.wheel.used);
  EXPECT_GE(fused.wheel.wheel_factors, static_cast<int>(fused.map.keyframes.size()) - 1);
  const double a_visual = Ate(GroundTruth(), visual), a_fused = Ate(GroundTruth(), fused);
  std::printf("corridor 12.5 s: rgbd %.4f m, wheel-rgbd %.4f m; baseline estimate %.4f m (true 0.51)\n", a_visual,
              a_fused, fused.wheel_nominal.baseline_m + fused.wheel.correction[2]);
  EXPECT_LT(a_fused, 0.006);  // measured 0.0040 (rgbd 0.0061)
  EXPECT_LT(a_fused, a_visual);
  // One floor plane: the body stays at its start height (world = the first body frame).
  double z_max = 0;
  for (const StampedPose& p : fused.trajectory) z_max = std::max(z_max, std::abs(p.T_wc.translation().z()));
  std::printf("wheel-rgbd largest height change %.4f m\n", z_max);
  EXPECT_LT(z_max, 0.01);
  // The calibration's uncertainty comes from the final BA.
  EXPECT_TRUE(std::isfinite(fused.wheel.covariance(0, 0)));
  EXPECT_GT(fused.wheel.covariance(0, 0), 0);
  EXPECT_TRUE(Logged(fused, "wheel calibration: radius left"));
}

// The offline back ends (loop/merge.h) read a saved run's wheels again: every keyframe
// step gets its wheel factor, which moves the camera as the tracked keyframes moved.
TEST_F(SimulatedCorridor, SavedRunWheelsGiveEveryKeyframeStepItsFactor) {
  const SlamRunResult fused = Track(Run(), "wheel-rgbd");
  const fs::path run = tmp_.path() / "wheel_run";
  fs::create_directories(run);
  WriteSlamRun(fused, SlamRunOptions::ForSystem(DepthSource::kDepthImage, true), run);
  const Map map = ReadMap(run / "map.bin");
  std::string why;
  std::optional<slam::SavedRunWheels> w = slam::LoadSavedRunWheels(run, map, &why);
  ASSERT_TRUE(w) << why;
  for (int k = 0; k < 3; ++k)  // the run's estimate, from summary.json
    EXPECT_NEAR(w->correction[k], fused.wheel.correction[k], 1e-12);
  slam::WorkingMap wm;
  std::vector<int64_t> ids;
  for (const MapKeyframe& mk : map.keyframes) {
    slam::Keyframe kf;
    kf.id = mk.id;
    kf.t_ns = mk.t_ns;
    kf.T_wc = mk.T_world_cam;
    wm.keyframes[mk.id] = kf;
    ids.push_back(mk.id);
  }
  ASSERT_GE(ids.size(), 5u);
  EXPECT_EQ(slam::AttachWheelFactors(*w, ids, &wm), static_cast<int>(ids.size()) - 1);
  std::vector<double> diff_m;
  for (size_t i = 1; i < ids.size(); ++i) {
    const slam::Keyframe& a = wm.keyframes.at(ids[i - 1]);
    const slam::Keyframe& b = wm.keyframes.at(ids[i]);
    ASSERT_TRUE(b.wheel);
    EXPECT_EQ(b.wheel_previous, a.id);
    const SE3 by_wheels = w->camera_from_wheel * b.wheel->CorrectedDelta(w->correction) * w->camera_from_wheel.inverse();
    const SE3 tracked = a.T_wc.inverse() * b.T_wc;
    diff_m.push_back((by_wheels.translation() - tracked.translation()).norm());
  }
  std::sort(diff_m.begin(), diff_m.end());
  const double median_m = diff_m[diff_m.size() / 2];
  std::printf("saved run's wheel factors: %zu; step difference to the tracked keyframes: median %.4f m, largest "
              "%.4f m (the simulated wheels slip)\n",
              ids.size() - 1, median_m, diff_m.back());
  EXPECT_LT(median_m, 0.012);
  EXPECT_LT(diff_m.back(), 0.04);
  // (In the wheel frame instead of the camera's, the forward steps would be sideways.)
  const slam::Keyframe& k1 = wm.keyframes.at(ids.back());
  const SE3 raw = k1.wheel->CorrectedDelta(w->correction);
  const SE3 tracked_last = wm.keyframes.at(k1.wheel_previous).T_wc.inverse() * k1.T_wc;
  EXPECT_GT((raw.translation() - tracked_last.translation()).norm(), 3 * median_m);
  EXPECT_EQ(slam::AttachWheelFactors(*w, ids, &wm), 0);  // already attached
  // A visual-only run, and a wheel run whose data set is gone, have none (and say why).
  Map visual = map;
  visual.metadata["system"] = "rgbd";
  EXPECT_FALSE(slam::LoadSavedRunWheels(run, visual, &why));
  EXPECT_EQ(why, "not a visual-wheel run");
  Map moved = map;
  moved.metadata["dataset"] = (tmp_.path() / "gone").string();
  EXPECT_FALSE(slam::LoadSavedRunWheels(run, moved, &why));
  EXPECT_NE(why.find("gone"), std::string::npos) << why;
}

TEST_F(SimulatedCorridor, WheelDeadReckoningDriftsWhereTheFusionDoesNot) {
  const auto ds = OpenDataset(Run());
  const WheelOdometryRun wheels = RunWheelOdometry(*ds);
  EXPECT_EQ(wheels.covered, wheels.stamps);
  EXPECT_NEAR(wheels.distance_m, 4.25, 0.05);  // measured 4.250 (the radii are within 0.4 %)
  EvalOptions eo;
  eo.align = "se3";
  const double a_wheels = Evaluate(GroundTruth(), wheels.trajectory, eo).ate_trans_m.rmse;
  const double a_fused = Ate(GroundTruth(), Track(Run(), "wheel-rgbd"));
  std::printf("corridor 12.5 s: wheel dead reckoning %.4f m, wheel-rgbd %.4f m\n", a_wheels, a_fused);
  EXPECT_LT(a_fused, 0.5 * a_wheels);
}

TEST_F(SimulatedCorridor, Deterministic) {
  const SlamRunResult a = Track(Run(), "wheel-rgbd");
  const SlamRunResult b = Track(Run(), "wheel-rgbd");
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i)
    EXPECT_EQ(a.trajectory[i].T_wc.translation(), b.trajectory[i].T_wc.translation());
  EXPECT_EQ(a.wheel.correction, b.wheel.correction);
}

TEST_F(SimulatedCorridor, BlackoutIsCarriedByTheWheelsThenVisionReattaches) {
  const fs::path run = Copy("blackout");
  const auto rgb = Images(run, "cam0");
  const auto depth = Images(run, "depth0");
  for (int k = 40; k < 60; ++k) {  // 2 s of black images without depth, while driving
    cv::imwrite(rgb[k].string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)));
    cv::imwrite(depth[k].string(), cv::Mat(480, 640, CV_16U, cv::Scalar::all(0)));
  }
  const SlamRunResult visual = Track(run, "rgbd");
  EXPECT_GE(visual.lost, 20);
  const SlamRunResult fused = Track(run, "wheel-rgbd");
  EXPECT_EQ(fused.lost, 0);
  EXPECT_EQ(fused.tracked, static_cast<int64_t>(fused.frames.size()));
  EXPECT_GE(fused.wheel.wheel_only_frames, 20);
  for (int k = 40; k < 60; ++k) EXPECT_TRUE(fused.frames[k].wheel_only) << k;
  EXPECT_TRUE(Logged(fused, "the wheels carry the pose"));
  EXPECT_TRUE(Logged(fused, "vision re-attached"));
  const double ate = Ate(GroundTruth(), fused);
  std::printf("corridor with a 2 s blackout: wheel-rgbd %.4f m over every frame\n", ate);
  EXPECT_LT(ate, 0.015);  // measured 0.0078
}

TEST_F(SimulatedCorridor, MonocularScaleIsMetricFromTheWheels) {
  const SlamRunResult r = Track(Run(), "wheel-mono");
  // The robot stands still for 1 s, so the map starts later; the frames before it get
  // the wheels' pose: every frame has one.
  EXPECT_EQ(r.lost, 0);
  EXPECT_EQ(r.tracked, static_cast<int64_t>(r.frames.size()));

  // SE(3) alignment, no scale: the wheels give the map its metres.
  const double ate = Ate(GroundTruth(), r);
  EvalOptions eo;
  eo.align = "sim3";
  const EvalResult sim3 = Evaluate(GroundTruth(), ToTrajectory(r.trajectory), eo);
  std::printf("corridor wheel-mono: ATE %.4f m (SE3), Sim(3) scale %.4f, %lld of %zu frames\n", ate, sim3.scale,
              static_cast<long long>(r.tracked), r.frames.size());
  EXPECT_LT(ate, 0.02);  // measured 0.0084
  EXPECT_NEAR(sim3.scale, 1.0, 0.02);  // measured 1.0069
  EXPECT_TRUE(Logged(r, "metric scale from the wheels"));
}

// A long still start (4.5 s, more than mono.max_reference_age frames): the monocular
// map starts once the robot drives, and the frames before it get the wheels' pose.
TEST(WheelMono, FramesBeforeTheMapArePosedByTheWheels) {
  test::TempDir tmp;
  sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/corridor_robot.yaml");
  o.trajectory.drive = {0, 0, 4.5, 0.5, 0, 3, 0.3, 20, 2.5};  // still, ahead, a curve
  o.duration_s = 10;
  o.camera.rate_hz = 10;
  sim::Simulate(o, tmp.path() / "run");
  const auto ds = OpenDataset(tmp.path() / "run");
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions::ForSystem(ResolveSystem(*ds, "wheel-mono"), true));
  EXPECT_EQ(r.lost, 0);
  EXPECT_EQ(r.tracked, static_cast<int64_t>(r.frames.size()));
  EXPECT_TRUE(Logged(r, "frames before the map initialisation posed by the wheels"));
  ASSERT_FALSE(r.frames.empty());
  EXPECT_TRUE(r.frames.front().wheel_only);
  TrajectoryReadOptions ro;
  ro.format = TrajectoryFormat::kEuroc;
  const Trajectory gt = ReadTrajectory(tmp.path() / "run/mav0/state_groundtruth_estimate0/data.csv", ro);
  const double ate = Ate(gt, r);
  std::printf("wheel-mono after a 4.5 s still start: %lld of %zu frames, ATE %.4f m (SE3)\n",
              static_cast<long long>(r.tracked), r.frames.size(), ate);
  EXPECT_LT(ate, 0.03);
}

TEST_F(SimulatedCorridor, MissingWheelStreamRunsVisualOnly) {
  const fs::path run = Copy("nowheel");
  fs::remove_all(run / "mav0/wheel0");
  const SlamRunResult r = Track(run, "wheel-rgbd");
  EXPECT_FALSE(r.wheel.used);
  EXPECT_TRUE(Logged(r, "no wheel stream (wheel0/): the run is visual only"));
  EXPECT_EQ(r.lost, 0);
}

TEST_F(SimulatedCorridor, ShortWheelStreamLeavesTheRestVisualOnly) {
  const fs::path run = Copy("short");
  const fs::path csv = run / "mav0/wheel0/data.csv";
  std::istringstream in(test::ReadText(csv));
  std::ostringstream out;
  int n = 0;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l[0] != '#' && ++n > 800) break;  // the first 8 s of 12.5
    out << l << "\n";
  }
  test::WriteText(csv, out.str());
  const SlamRunResult r = Track(run, "wheel-rgbd");
  ASSERT_TRUE(r.wheel.used);
  EXPECT_GT(r.wheel.uncovered_frames, 30);
  EXPECT_TRUE(Logged(r, "frames outside it are tracked visual only"));
  EXPECT_EQ(r.lost, 0);
}

TEST_F(SimulatedCorridor, UnsortedWheelStampsAndMissingCalibrationKeysAreInputErrors) {
  {
    const fs::path run = Copy("unsorted");
    const fs::path csv = run / "mav0/wheel0/data.csv";
    std::istringstream in(test::ReadText(csv));
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    std::swap(lines[10], lines[11]);
    std::string text;
    for (const std::string& l : lines) text += l + "\n";
    test::WriteText(csv, text);
    try {
      OpenDataset(run);
      FAIL() << "unsorted wheel stamps accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("wheel0/data.csv:12"), std::string::npos) << e.what();
    }
  }
  {
    const fs::path run = Copy("nobaseline");
    const fs::path yaml = run / "mav0/wheel0/sensor.yaml";
    std::istringstream in(test::ReadText(yaml));
    std::string text;
    for (std::string l; std::getline(in, l);)
      if (l.rfind("baseline_m", 0) != 0) text += l + "\n";
    test::WriteText(yaml, text);
    try {
      OpenDataset(run);
      FAIL() << "wheel calibration without a baseline accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("baseline_m"), std::string::npos) << e.what();
    }
  }
}

// A robot that stands for a minute: the wheels read zero (noise only) and the pose must
// not drift. 320x240 at 5 Hz keeps the rendering short (~40 s).
TEST(WheelSystem, StandingStillForAMinuteDoesNotDrift) {
  test::TempDir tmp;
  sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/corridor_robot.yaml");
  o.trajectory.drive = {0, 0, 60, 0.5, 0, 2, 0, 0, 1};
  o.duration_s = 63;
  o.camera.rate_hz = 5;
  o.camera.width = 320;
  o.camera.height = 240;
  o.camera.intrinsics = {200, 200, 159.5, 119.5};
  sim::Simulate(o, tmp.path() / "run");
  const auto ds = OpenDataset(tmp.path() / "run");
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kDepthImage, true));
  EXPECT_EQ(r.lost, 0);
  ASSERT_GT(r.trajectory.size(), 300u);
  const TimeNs t0 = r.trajectory.front().t_ns;
  double still_max = 0;
  for (const StampedPose& p : r.trajectory)
    if (p.t_ns - t0 < 59 * kNsPerSecond) still_max = std::max(still_max, p.T_wc.translation().norm());
  const SlamRunResult v = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kDepthImage, false));
  double visual_max = 0;
  for (const StampedPose& p : v.trajectory)
    if (p.t_ns - t0 < 59 * kNsPerSecond) visual_max = std::max(visual_max, p.T_wc.translation().norm());
  std::printf("standing 60 s: largest displacement %.5f m (camera alone %.5f m)\n", still_max, visual_max);
  EXPECT_LT(still_max, 0.006);  // measured 0.0044 m, millimetre jitter that does not grow (camera alone 0.0046)
  EXPECT_LT(still_max, 1.2 * visual_max);
}

TEST(WheelSystem, UnknownSystemNamesAreRejected) {
  SlamRunOptions o;
  o.system = "wheel-auto";
  EXPECT_THROW(o.Check(), InputError);
  o.system = "wheel-rgbd";
  EXPECT_NO_THROW(o.Check());
  EXPECT_TRUE(IsWheelSystem("wheel-mono"));
  EXPECT_FALSE(IsWheelSystem("mono"));
}

}  // namespace
}  // namespace inspectmap
