// The sliding-window VIO end to end: simulated EuRoC-layout runs replaying the real
// V1_01_easy motion in the vicon room (a still start; and in motion, from 15 s in),
// exact ground truth; the real EuRoC V1_01 slice (the MAV stands still); failure
// handling (IMU gaps, black frames) and bad input (no IMU, images outside the IMU,
// unsorted IMU stamps).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "estimator/vio_run.h"
#include "eval/evaluate.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "geometry/align.h"
#include "sim/simulator.h"
#include "sim/world.h"
#include "util/stats.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(INSPECTMAP_SOURCE_DIR); }

double AteRmse(const Trajectory& ref, const Trajectory& est, const std::string& align = "se3") {
  EvalOptions eo;
  eo.align = align;
  eo.interpolate_ref = true;
  return Evaluate(ref, est, eo).ate_trans_m.rmse;
}

// Rewrites mav0/imu0/data.csv keeping the rows `keep` accepts.
void FilterImu(const fs::path& run, const std::function<bool(TimeNs)>& keep) {
  const fs::path csv = run / "mav0/imu0/data.csv";
  std::ifstream in(csv);
  std::ostringstream out;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || keep(std::stoll(line.substr(0, line.find(','))))) out << line << "\n";
  }
  in.close();
  test::WriteText(csv, out.str());
}

// Replaces the cam0 images with index in [first, last] by black images.
void BlackOut(const fs::path& run, int first, int last) {
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(run / "mav0/cam0/data")) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  const cv::Mat probe = cv::imread(images.front().string(), cv::IMREAD_UNCHANGED);
  for (int k = first; k <= last; ++k)
    cv::imwrite(images[static_cast<size_t>(k)].string(), cv::Mat::zeros(probe.size(), probe.type()));
}

// Multiplies frames first..last by `gain` (saturating: over- or under-exposed).
void Expose(const fs::path& run, int first, int last, double gain) {
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(run / "mav0/cam0/data")) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  for (int k = first; k <= last; ++k) {
    cv::Mat img = cv::imread(images[static_cast<size_t>(k)].string(), cv::IMREAD_UNCHANGED), out;
    img.convertTo(out, img.type(), gain);
    cv::imwrite(images[static_cast<size_t>(k)].string(), out);
  }
}

// 20 s of the real V1_01 motion from its start (the MAV stands still for ~4 s, then
// flies), and 8 s from 15 s in (flying from the first image); rendered once, with EuRoC's
// stereo baseline (cam1, 0.11 m).
class SimulatedV101 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    if (!fs::exists(test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt")) return;  // SetUp() skips
    sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/euroc/V1_01_easy.yaml");
    o.trajectory.replay_file = (test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
    o.duration_s = 20.0;
    o.camera.stereo = true;  // cam1 for the stereo + IMU tests (the others read cam0 only)
    sim::Simulate(o, dir_->path() / "still");
    o.duration_s = 8.0;
    o.trajectory.replay_start_s = 15.0;
    sim::Simulate(o, dir_->path() / "moving");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  void SetUp() override { IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt"); }
  fs::path Copy(const std::string& which) const {
    const fs::path out = tmp_.path() / which;
    fs::copy(dir_->path() / which, out, fs::copy_options::recursive);
    return out;
  }
  static fs::path Run(const std::string& which) { return dir_->path() / which; }
  static test::TempDir* dir_;
  test::TempDir tmp_;
};
test::TempDir* SimulatedV101::dir_ = nullptr;

TEST_F(SimulatedV101, StillStartTracksEveryFrameWithMetricScale) {
  const auto ds = OpenDataset(Run("still"));
  const VioRunResult r = RunVio(*ds, {});
  const Trajectory& gt = ds->ground_truth().value();
  const double ate = AteRmse(gt, r.trajectory);
  const double ate_posyaw = AteRmse(gt, r.trajectory, "posyaw");
  std::printf("V1_01 replay 20 s (still start): ATE %.4f m (posyaw %.4f), %lld of %lld with a pose, %zu keyframes\n",
              ate, ate_posyaw, static_cast<long long>(r.tracked), static_cast<long long>(r.images),
              r.map.keyframes.size());
  EXPECT_EQ(r.images, 401);
  EXPECT_EQ(r.tracked, 401);
  EXPECT_EQ(r.resets, 0);
  ASSERT_TRUE(r.init.done);
  EXPECT_EQ(r.init.method, "still");
  EXPECT_LT(ate, 0.02);  // measured 0.0120 m (semi-direct front end; KLT 0.0057 m)
  EXPECT_LT(ate_posyaw, 0.02);
  // The biases at the end against the simulated truth.
  const TrajectoryPose& last = r.trajectory.poses.back();
  const TrajectoryPose& truth = gt.poses.back();
  EXPECT_LT((*last.gyro_bias - *truth.gyro_bias).norm(), 1e-3);
  EXPECT_LT((*last.accel_bias - *truth.accel_bias).norm(), 0.08);
  EXPECT_NO_THROW(r.map.Validate());
  EXPECT_GT(r.map.points.size(), 100u);
}

TEST_F(SimulatedV101, InMotionInitialisationEstimatesScaleAndGravity) {
  const auto ds = OpenDataset(Run("moving"));
  const VioRunResult r = RunVio(*ds, {});
  const Trajectory& gt = ds->ground_truth().value();
  ASSERT_TRUE(r.init.done);
  EXPECT_EQ(r.init.method, "in_motion");
  const double ate = AteRmse(gt, r.trajectory);
  // Gravity in the IMU frame at the initialisation against the truth (nearest pose).
  auto it = std::lower_bound(gt.poses.begin(), gt.poses.end(), r.init.t_ns,
                             [](const TrajectoryPose& p, TimeNs t) { return p.t_ns < t; });
  ASSERT_NE(it, gt.poses.end());
  const Eigen::Vector3d g_true = it->world_from_body.rotation().inverse() * Eigen::Vector3d(0, 0, -9.81);
  const double g_err_deg =
      std::acos(std::clamp(g_true.normalized().dot(r.init.gravity_in_imu.normalized()), -1.0, 1.0)) * 180 / M_PI;
  std::printf("V1_01 replay 8 s in motion: init at %.2f s (scale %.4f, gravity error %.2f deg), ATE %.4f m, "
              "%lld of %lld with a pose\n",
              NsToSeconds(r.init.t_ns - ds->cameras()[0].records.front().t_ns), r.init.scale, g_err_deg, ate,
              static_cast<long long>(r.tracked), static_cast<long long>(r.images));
  EXPECT_GE(r.tracked, 150);  // of 161
  EXPECT_EQ(r.resets, 0);
  EXPECT_LT(ate, 0.03);
  EXPECT_LT(g_err_deg, 1.0);
  // The inertial-only MAP ran after the linear alignment and kept the scale (measured
  // 0.1733 vs 0.1738) and the accelerometer bias near zero (its tight prior).
  EXPECT_TRUE(r.init.inertial_only_map);
  EXPECT_NEAR(r.init.scale / r.init.scale_linear, 1.0, 0.05);
  EXPECT_LT(r.init.accel_bias.norm(), 0.05);
}

// Issue 16: the two front ends and the line landmarks on the same 20 s replay.
// On the 60 s replays semi-direct is the more accurate (docs/vio.md: 0.004 vs 0.011 m on
// V1_01); on these first 20 s, most of them the still start and the take-off, it is not
// (measured 0.0120 vs 0.0057 m): few of its tracks reach a depth before the motion starts.
// Distance from p to the nearest surface of the world, along 14 directions (the axes and
// the diagonals): an upper bound, exact for surfaces square to one of them.
double SurfaceDistance(const sim::World& world, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z) {
        const int n = std::abs(x) + std::abs(y) + std::abs(z);
        if (n != 1 && n != 3) continue;
        const Eigen::Vector3d d = Eigen::Vector3d(x, y, z).normalized();
        sim::Hit hit;
        if (world.Intersect(p, d, 0.0, 20.0, &hit)) best = std::min(best, hit.t);
      }
  return best;
}

TEST_F(SimulatedV101, BothFrontEndsTrackTheReplay) {
  const auto ds = OpenDataset(Run("still"));
  VioRunOptions klt;
  klt.vio.frontend.tracking = "klt";
  const VioRunResult a = RunVio(*ds, klt), b = RunVio(*ds, {});
  const Trajectory& gt = ds->ground_truth().value();
  const double ate_klt = AteRmse(gt, a.trajectory), ate_sd = AteRmse(gt, b.trajectory);
  std::printf("V1_01 replay 20 s: ATE KLT %.4f m, semi-direct %.4f m\n", ate_klt, ate_sd);
  EXPECT_EQ(b.tracked, 401);
  EXPECT_EQ(b.resets, 0);
  EXPECT_LT(ate_sd, 0.015);
  EXPECT_LT(ate_klt, 0.01);
  EXPECT_EQ(a.tracked, 401);
  for (const VioFrameResult& f : b.frames) ASSERT_TRUE(f.semi_direct.has_value());
  int aligned = 0;
  for (const VioFrameResult& f : b.frames) aligned += f.semi_direct->aligned ? 1 : 0;
  EXPECT_GT(aligned, 300);  // of 401: every frame once the window has depths
}

TEST_F(SimulatedV101, LineLandmarksEnterTheWindowAndTheMap) {
  const auto ds = OpenDataset(Run("still"));
  VioRunOptions o;
  o.vio.lines.enabled = true;
  const VioRunResult r = RunVio(*ds, o);
  const double ate = AteRmse(ds->ground_truth().value(), r.trajectory);
  std::printf("V1_01 replay 20 s with lines: ATE %.4f m, %lld lines triangulated, %zu in the map, "
              "%lld degenerate\n",
              ate, static_cast<long long>(r.lines.triangulated), r.map.lines.size(),
              static_cast<long long>(r.lines.degenerate));
  EXPECT_EQ(r.tracked, 401);
  EXPECT_EQ(r.resets, 0);
  EXPECT_LT(ate, 0.015);
  EXPECT_GT(r.lines.keyframes, 30);
  EXPECT_GT(r.lines.triangulated, 50);
  EXPECT_GT(r.lines.degenerate, 0);  // counted, not used
  EXPECT_GT(r.map.lines.size(), 50u);
  int with_lines = 0;
  for (const VioFrameResult& f : r.frames) with_lines += f.lines > 0 ? 1 : 0;
  EXPECT_GT(with_lines, 20);
  // The map's line endpoints are finite and near the room (the vicon room is ~8 m wide).
  for (const MapLine& l : r.map.lines) {
    ASSERT_TRUE(l.start.allFinite() && l.end.allFinite());
    EXPECT_LT(l.start.norm(), 40.0);
  }
  // Line accuracy against the simulated world: the map in the world's frame (the
  // trajectory's rigid fit to the ground truth), each line sampled at 5 points, each
  // sample's distance to the nearest surface; map points the same way for comparison.
  sim::World world = sim::LoadWorld(SourceDir() / "configs/sim/worlds/vicon_room.yaml");
  world.Build();
  std::vector<Eigen::Vector3d> est, ref;
  for (const TrajectoryPose& p : r.trajectory.poses)
    if (auto g = ds->ground_truth()->PoseAt(p.t_ns)) est.push_back(p.world_from_body.translation()), ref.push_back(g->translation());
  const Sim3 fit = AlignUmeyama(est, ref, false);
  std::vector<double> line_err, point_err;
  for (const MapLine& l : r.map.lines) {
    std::vector<double> e;
    for (double a : {0.0, 0.25, 0.5, 0.75, 1.0}) e.push_back(SurfaceDistance(world, fit * (l.start + a * (l.end - l.start))));
    line_err.push_back(Percentile(e, 0.5));
  }
  for (const MapPoint& p : r.map.points) point_err.push_back(SurfaceDistance(world, fit * p.position));
  auto within = [](const std::vector<double>& v, double d) {
    return std::count_if(v.begin(), v.end(), [d](double x) { return x < d; }) / std::max<double>(v.size(), 1);
  };
  std::printf("lines: median distance to the nearest surface %.3f m, %.0f %% within 5 cm (%zu lines); points %.3f m, "
              "%.0f %% within 5 cm (%zu)\n",
              Percentile(line_err, 0.5), 100 * within(line_err, 0.05), line_err.size(), Percentile(point_err, 0.5),
              100 * within(point_err, 0.05), point_err.size());
  // Measured: lines 0.009 m median, 97 % within 5 cm; points 0.017 m, 82 %.
  EXPECT_LT(Percentile(line_err, 0.5), 0.02);
  EXPECT_GT(within(line_err, 0.05), 0.9);
}

// Issue 16's bad input: exposure jumps (the semi-direct alignment's gain absorbs them or
// the frame falls back to the IMU prediction) and frames without any line (black) with
// lines on: no reset, every frame keeps a pose.
TEST_F(SimulatedV101, ExposureJumpsAndFramesWithoutLinesKeepTracking) {
  const fs::path run = Copy("still");
  Expose(run, 150, 160, 2.2);  // over-exposed, much of it saturated
  Expose(run, 250, 255, 0.35);  // under-exposed
  BlackOut(run, 300, 302);      // no texture, no lines
  VioRunOptions o;
  o.vio.lines.enabled = true;
  const auto ds = OpenDataset(run);
  const VioRunResult r = RunVio(*ds, o);
  const double ate = AteRmse(ds->ground_truth().value(), r.trajectory);
  std::printf("V1_01 replay 20 s, exposure jumps and black frames, lines on: ATE %.4f m, %lld IMU-only\n", ate,
              static_cast<long long>(r.imu_only));
  EXPECT_EQ(r.resets, 0);
  EXPECT_EQ(r.tracked + r.imu_only, 401);
  EXPECT_LT(ate, 0.02);  // measured 0.0123 m (0.0118 m without the bad frames)
  int not_aligned = 0;
  for (const VioFrameResult& f : r.frames)
    if (f.index >= 150 && f.index <= 160 && f.semi_direct) not_aligned += f.semi_direct->aligned ? 0 : 1;
  std::printf("  over-exposed frames without a sparse alignment: %d of 11\n", not_aligned);
}

TEST_F(SimulatedV101, Deterministic) {
  const auto ds = OpenDataset(Run("moving"));
  VioRunOptions o;
  o.max_frames = 60;
  const VioRunResult a = RunVio(*ds, o), b = RunVio(*ds, o);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t k = 0; k < a.trajectory.size(); ++k) {
    EXPECT_EQ(a.trajectory.poses[k].world_from_body.translation(), b.trajectory.poses[k].world_from_body.translation());
    EXPECT_EQ(a.trajectory.poses[k].world_from_body.quaternion().coeffs(),
              b.trajectory.poses[k].world_from_body.quaternion().coeffs());
  }
}

TEST_F(SimulatedV101, ShortVisualLossIsBridgedByTheImu) {
  const fs::path run = Copy("moving");
  BlackOut(run, 80, 85);  // 0.3 s
  const VioRunResult r = RunVio(*OpenDataset(run), {});
  EXPECT_EQ(r.resets, 0);
  EXPECT_EQ(r.imu_only, 6);
  for (int k = 80; k <= 85; ++k) EXPECT_EQ(r.frames[static_cast<size_t>(k)].status, VioStatus::kImuOnly) << k;
  EXPECT_EQ(r.frames[90].status, VioStatus::kTracking);
  const double ate = AteRmse(OpenDataset(run)->ground_truth().value(), r.trajectory);
  EXPECT_LT(ate, 0.05);
}

TEST_F(SimulatedV101, LongVisualLossResetsWithALogLine) {
  const fs::path run = Copy("moving");
  BlackOut(run, 60, 120);  // 3 s
  VioRunOptions o;
  o.vio.max_imu_only_s = 1.0;  // the default (5 s, ORB-SLAM3's) is longer than this run allows
  const VioRunResult r = RunVio(*OpenDataset(run), o);
  EXPECT_EQ(r.resets, 1);
  bool logged = false;
  for (const std::string& l : r.log) logged |= l.find("reset: visual loss") != std::string::npos;
  EXPECT_TRUE(logged);
  // Re-initialised in motion after the loss.
  EXPECT_EQ(r.frames.back().status, VioStatus::kTracking);
}

TEST_F(SimulatedV101, ImuGapBreaksAndReinitialises) {
  const fs::path run = Copy("moving");
  const TimeNs t0 = OpenDataset(run)->cameras()[0].records.front().t_ns;
  FilterImu(run, [&](TimeNs t) { return t < t0 + SecondsToNs(4.0) || t > t0 + SecondsToNs(4.3); });
  const VioRunResult r = RunVio(*OpenDataset(run), {});
  EXPECT_EQ(r.resets, 1);
  bool logged = false;
  for (const std::string& l : r.log) logged |= l.find("reset: IMU gap") != std::string::npos;
  EXPECT_TRUE(logged);
  EXPECT_EQ(r.frames.back().status, VioStatus::kTracking);
}

TEST_F(SimulatedV101, ImagesOutsideTheImuAreSkippedAndCounted) {
  const fs::path run = Copy("moving");
  const TimeNs t0 = OpenDataset(run)->cameras()[0].records.front().t_ns;
  FilterImu(run, [&](TimeNs t) { return t >= t0 + SecondsToNs(0.98); });
  const VioRunResult r = RunVio(*OpenDataset(run), {});
  EXPECT_EQ(r.skipped, 20);
  EXPECT_EQ(r.frames[0].status, VioStatus::kSkipped);
  EXPECT_GT(r.tracked, 100);  // of 141 with IMU (measured 121: the in-motion init waits for excitation)
}

TEST_F(SimulatedV101, ImuRateAndSaturationAreWarnedAbout) {
  const fs::path run = Copy("moving");
  // sensor.yaml says 100 Hz; the stream is 200 Hz.
  std::string yaml = test::ReadText(run / "mav0/imu0/sensor.yaml");
  yaml.replace(yaml.find("rate_hz: 200"), 12, "rate_hz: 100");
  test::WriteText(run / "mav0/imu0/sensor.yaml", yaml);
  // Three readings at the ADIS16448's 18 g.
  std::ifstream in(run / "mav0/imu0/data.csv");
  std::ostringstream out;
  int k = 0;
  for (std::string l; std::getline(in, l); ++k) {
    if (k >= 500 && k < 503) l = l.substr(0, l.rfind(',')) + ",176.6";
    out << l << "\n";
  }
  in.close();
  test::WriteText(run / "mav0/imu0/data.csv", out.str());
  VioRunOptions o;
  o.max_frames = 20;
  const VioRunResult r = RunVio(*OpenDataset(run), o);
  EXPECT_NEAR(r.imu_rate_hz, 200.0, 1.0);
  EXPECT_EQ(r.saturated_samples, 3);
  std::string log;
  for (const std::string& l : r.log) log += l + "\n";
  EXPECT_NE(log.find("measured IMU rate 200.0 Hz differs from sensor.yaml's 100.0 Hz"), std::string::npos) << log;
  EXPECT_NE(log.find("3 accelerometer samples at or beyond 176 m/s^2"), std::string::npos) << log;
}

TEST_F(SimulatedV101, NoImuIsOneClearError) {
  const fs::path run = Copy("moving");
  fs::remove_all(run / "mav0/imu0");
  try {
    RunVio(*OpenDataset(run), {});
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no IMU"), std::string::npos) << e.what();
  }
}

TEST_F(SimulatedV101, UnsortedImuStampsNameTheFileAndLine) {
  const fs::path run = Copy("moving");
  const fs::path csv = run / "mav0/imu0/data.csv";
  std::ifstream in(csv);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  std::swap(lines[10], lines[11]);
  std::string text;
  for (const auto& l : lines) text += l + "\n";
  test::WriteText(csv, text);
  try {
    OpenDataset(run);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("data.csv"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 12) << e.what();
  }
}

// Stereo + IMU (vio.stereo): cam1's reprojections observe depth and scale.
VioRunOptions Stereo() {
  VioRunOptions o;
  o.vio.stereo = true;
  return o;
}

double MeanStereoMatches(const VioRunResult& r) {
  std::vector<double> m;
  for (const VioFrameResult& f : r.frames)
    if (f.stereo_matches >= 0) m.push_back(f.stereo_matches);
  return m.empty() ? 0.0 : Mean(m);
}

TEST_F(SimulatedV101, StereoImuTracksEveryFrame) {
  const auto ds = OpenDataset(Run("still"));
  const VioRunResult mono = RunVio(*ds, {}), r = RunVio(*ds, Stereo());
  const Trajectory& gt = ds->ground_truth().value();
  const double ate = AteRmse(gt, r.trajectory), ate_mono = AteRmse(gt, mono.trajectory);
  std::printf("V1_01 replay 20 s (still start): stereo + IMU ATE %.4f m (mono + IMU %.4f), %.1f stereo matches "
              "per frame, %zu map points (mono %zu)\n",
              ate, ate_mono, MeanStereoMatches(r), r.map.points.size(), mono.map.points.size());
  EXPECT_TRUE(r.stereo);
  EXPECT_EQ(r.tracked, 401);
  EXPECT_EQ(r.resets, 0);
  EXPECT_EQ(r.unpaired, 0);
  EXPECT_LT(ate, 0.010);
  EXPECT_GT(MeanStereoMatches(r), 80);
  for (const VioFrameResult& f : mono.frames) ASSERT_EQ(f.stereo_matches, -1);
  // Points enter from one frame's stereo pair: more of them than monocular.
  EXPECT_GT(r.map.points.size(), mono.map.points.size());
  EXPECT_NO_THROW(r.map.Validate());
}

TEST_F(SimulatedV101, StereoImuInitialisesInMotionWithMetricScale) {
  const auto ds = OpenDataset(Run("moving"));
  const VioRunResult r = RunVio(*ds, Stereo());
  const Trajectory& gt = ds->ground_truth().value();
  ASSERT_TRUE(r.init.done);
  EXPECT_EQ(r.init.method, "in_motion");
  EvalOptions eo;
  eo.align = "sim3";
  eo.interpolate_ref = true;
  const EvalResult sim3 = Evaluate(gt, r.trajectory, eo);
  const double ate = AteRmse(gt, r.trajectory);
  std::printf("V1_01 replay 8 s in motion, stereo + IMU: ATE %.4f m, Sim(3) scale %.4f, %lld of %lld with a pose\n",
              ate, sim3.scale, static_cast<long long>(r.tracked), static_cast<long long>(r.images));
  EXPECT_GE(r.tracked, 150);  // of 161
  EXPECT_EQ(r.resets, 0);
  EXPECT_LT(ate, 0.03);
  EXPECT_NEAR(sim3.scale, 1.0, 0.02);
}

// Consistency (vio.covariance): the NEES of the keyframes' position and rotation against
// the exact truth. A consistent estimator has a mean of 6 for the pose; the IMU noise is
// inflated 2x by default (imu_noise_scale, chosen on the real IMU streams), so on the
// synthetic IMU the window is under-confident (measured mono 0.9, stereo 3.3 on the
// 30 s V1_01 replay). Over-confidence (a mean far above 6, what inconsistent
// linearisation points in the marginalisation produce) is the failure this catches.
TEST_F(SimulatedV101, CovarianceIsConsistentWithTheTruth) {
  const auto ds = OpenDataset(Run("still"));
  for (bool stereo : {false, true}) {
    VioRunOptions o = stereo ? Stereo() : VioRunOptions{};
    o.vio.covariance = true;
    const VioRunResult r = RunVio(*ds, o);
    ASSERT_TRUE(r.consistency.has_value());
    const VioConsistency& c = *r.consistency;
    std::printf("V1_01 replay 20 s, %s: NEES over %d keyframes: pose %.2f (position %.2f, rotation %.2f), "
                "%.0f %% within the 95 %% bound\n",
                stereo ? "stereo + IMU" : "mono + IMU", c.keyframes, c.nees_pose_mean, c.nees_position_mean,
                c.nees_rotation_mean, 100 * c.within95_pose);
    EXPECT_GT(c.keyframes, 40);
    EXPECT_LT(c.nees_pose_mean, 12.0);
    EXPECT_GT(c.nees_pose_mean, 0.2);
    EXPECT_GT(c.within95_pose, 0.8);
    // The same trajectory as without the covariance (it is computed after the solve).
    VioRunOptions plain = stereo ? Stereo() : VioRunOptions{};
    const VioRunResult p = RunVio(*ds, plain);
    ASSERT_EQ(p.trajectory.poses.size(), r.trajectory.poses.size());
    EXPECT_EQ(p.trajectory.poses.back().world_from_body.translation(),
              r.trajectory.poses.back().world_from_body.translation());
    // covariance.csv: one row per keyframe with a covariance, positive variances.
    test::TempDir out;
    WriteVioRun(r, o, out.path());
    std::ifstream in(out.path() / "covariance.csv");
    std::string header, row;
    std::getline(in, header);
    EXPECT_EQ(header.substr(0, 12), "t_s,P00,P01,");
    int rows = 0;
    while (std::getline(in, row)) ++rows;
    EXPECT_GE(rows, c.keyframes);
  }
}

// A right image that is missing or damaged: that frame is tracked monocular (logged,
// counted), the run goes on with every frame.
TEST_F(SimulatedV101, MissingAndDamagedRightImagesAreTrackedMonocular) {
  const fs::path run = Copy("still");
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(run / "mav0/cam1/data")) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  fs::remove(images[100]);
  test::WriteText(images[200], "not a png");
  const VioRunResult r = RunVio(*OpenDataset(run), Stereo());
  EXPECT_EQ(r.tracked, 401);
  EXPECT_EQ(r.resets, 0);
  EXPECT_EQ(r.unpaired, 2);
  EXPECT_EQ(r.frames[100].stereo_matches, -1);
  EXPECT_GT(r.frames[101].stereo_matches, 50);
  std::string log;
  for (const std::string& l : r.log) log += l + "\n";
  EXPECT_NE(log.find("frame 100 "), std::string::npos) << log;
  EXPECT_NE(log.find("frame 200 "), std::string::npos) << log;
  EXPECT_NE(log.find("2 left images without a usable right image"), std::string::npos) << log;
}

TEST_F(SimulatedV101, StereoWithoutASecondCameraIsOneClearError) {
  const fs::path run = Copy("moving");
  fs::remove_all(run / "mav0/cam1");
  try {
    RunVio(*OpenDataset(run), Stereo());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no second camera (cam1)"), std::string::npos) << e.what();
  }
}

TEST(VioRun, RealEurocV101StaticSliceHoldsStill) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const auto ds = OpenDataset(test::SharedDataDir() / "euroc/V1_01_easy_first95");
  for (bool stereo : {false, true}) {
    const VioRunResult r = RunVio(*ds, stereo ? Stereo() : VioRunOptions{});
    ASSERT_TRUE(r.init.done);
    EXPECT_EQ(r.init.method, "still");
    EXPECT_EQ(r.resets, 0);
    EXPECT_GE(r.tracked, 90);
    const SE3& first = r.trajectory.poses.front().world_from_body;
    double drift = 0, rot = 0;
    for (const TrajectoryPose& p : r.trajectory.poses) {
      const SE3 d = first.inverse() * p.world_from_body;
      drift = std::max(drift, d.translation().norm());
      rot = std::max(rot, d.rotation().angle() * 180 / M_PI);
    }
    std::printf("real V1_01 slice (still, %s): %lld of %lld with a pose, largest drift %.4f m, %.3f deg\n",
                stereo ? "stereo + IMU" : "mono + IMU", static_cast<long long>(r.tracked),
                static_cast<long long>(r.images), drift, rot);
    EXPECT_LT(drift, 0.02) << (stereo ? "stereo" : "mono");
    EXPECT_LT(rot, 0.5) << (stereo ? "stereo" : "mono");
    if (stereo) EXPECT_GT(MeanStereoMatches(r), 50);  // the real cam1
  }
}

}  // namespace
}  // namespace inspectmap
