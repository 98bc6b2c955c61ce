// The monocular system end to end: the real KITTI 07 slice (160 frames, 90.6 m; beside
// ORB-SLAM3 mono on the same frames), a simulated EuRoC-layout run replaying the real
// V1_01_easy motion (cam0 only, exact ground truth), and sequences that never reach
// enough parallax. Scale is not observable: every ATE is after a Sim(3) alignment.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>

#include "eval/evaluate.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "sim/simulator.h"
#include "slam/slam_run.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(INSPECTMAP_SOURCE_DIR); }

EvalResult EvalSim3(const Trajectory& ref, const SlamRunResult& r) {
  EvalOptions eo;
  eo.align = "sim3";
  eo.interpolate_ref = true;
  return Evaluate(ref, ToTrajectory(r.trajectory), eo);
}

TEST(MonoRun, RealKitti07Slice) {
  IM_REQUIRE_SHARED_DATA("kitti/07_first160");
  const fs::path dir = test::SharedDataDir() / "kitti/07_first160";
  DatasetOptions dso;
  dso.ground_truth = (dir / "poses_07_first160_from_egusa.txt").string();
  const auto ds = OpenDataset(dir, dso);
  EXPECT_EQ(ResolveSystem(*ds, "auto"), DepthSource::kMono);
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kMono));
  EXPECT_EQ(r.pairs, 160);
  const EvalResult e = EvalSim3(ds->ground_truth().value(), r);
  EvalOptions eo;
  eo.align = "sim3";
  eo.interpolate_ref = true;
  const EvalResult kf = Evaluate(ds->ground_truth().value(), ToTrajectory(r.keyframes), eo);
  std::printf("real KITTI 07 slice, mono: ATE %.4f m (sim3, scale %.3f) over %lld of 160 frames, %.4f m over its "
              "%zu keyframes, %zu points (ORB-SLAM3 mono keyframes: 0.325 m)\n",
              e.ate_trans_m.rmse, e.scale, static_cast<long long>(r.tracked), kf.ate_trans_m.rmse,
              r.map.keyframes.size(), r.map.points.size());
  EXPECT_GE(r.tracked, 158);
  // Measured 0.2575 m over all frames, 0.2368 m over the 71 keyframes. The slice is
  // chaotic: RANSAC seeds 0-7 of the initialisation gave 0.2575-0.3375 m over all frames
  // and 0.24-0.32 m over the keyframes (ORB-SLAM3's protocol: its 0.325 m is of its 71),
  // so the bounds are of that spread, not of seed 0.
  EXPECT_LT(e.ate_trans_m.rmse, 0.36);
  EXPECT_LT(kf.ate_trans_m.rmse, 0.325);
}

// 6 s of the real V1_01_easy motion from 10 s in, cam0 of the simulated stereo rig.
TEST(MonoRun, SimulatedViconReplay) {
  test::TempDir tmp;
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/vicon_room_stereo.yaml");
  o.trajectory.replay_file = (test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt").string();
  o.duration_s = 6.0;
  o.trajectory.replay_start_s = 10.0;
  o.camera.stereo = false;
  sim::Simulate(o, tmp.path() / "run");
  const auto ds = OpenDataset(tmp.path() / "run");
  EXPECT_EQ(ResolveSystem(*ds, "auto"), DepthSource::kMono);
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kMono));
  const EvalResult e = EvalSim3(ds->ground_truth().value(), r);
  std::printf("simulated vicon replay, mono: ATE %.4f m (sim3, scale %.3f), %lld of %lld frames, %zu keyframes\n",
              e.ate_trans_m.rmse, e.scale, static_cast<long long>(r.tracked), static_cast<long long>(r.pairs),
              r.map.keyframes.size());
  EXPECT_GE(r.tracked, r.pairs - 10);
  EXPECT_LT(e.ate_trans_m.rmse, 0.04);  // measured 0.0270
}

// A sideways move (to start the map), then the camera turns on the spot: the rotation
// is tracked against the map (or the frames are lost), and the position never jumps.
TEST(MonoRun, PureRotationSpanIsTrackedWithoutJumps) {
  IM_REQUIRE_SHARED_DATA("euroc/groundtruth/V1_01_easy.txt");
  test::TempDir tmp;
  sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/vicon_room_stereo.yaml");
  o.camera.stereo = false;
  // The start pose of the real V1_01 flight (raised as the scenario does), then 1.5 s
  // along the camera's x axis (0.45 m), then 2.5 s of +-25 deg about its y axis.
  const Trajectory v101 = ReadTrajectory(test::SharedDataDir() / "euroc/groundtruth/V1_01_easy.txt");
  const SE3 start = v101.poses.front().world_from_body;
  const Eigen::Matrix3d R_bc = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(
                                   o.camera.body_from_camera.data()).topLeftCorner<3, 3>();
  const Eigen::Vector3d cam_x = start.rotation().matrix() * R_bc.col(0);
  const Eigen::Vector3d cam_y = start.rotation().matrix() * R_bc.col(1);
  Trajectory motion;
  const TimeNs t0 = v101.poses.front().t_ns;
  for (int k = 0; k <= 800; ++k) {  // 200 Hz, 4 s
    const double t = k / 200.0;
    TrajectoryPose p;
    p.t_ns = t0 + static_cast<TimeNs>(k) * 5000000;
    const double s = std::min(t, 1.5) / 1.5;
    const double along = 0.45 * (s * s * (3 - 2 * s));  // smooth start and stop
    const double yaw = t <= 1.5 ? 0.0 : 25.0 * M_PI / 180.0 * std::sin(2 * M_PI * (t - 1.5) / 2.5);
    p.world_from_body = SE3(SO3::Exp(cam_y * yaw) * start.rotation(),
                            start.translation() + Eigen::Vector3d(0, 0, 0.3) + cam_x * along);
    motion.poses.push_back(p);
  }
  WriteTrajectory(tmp.path() / "motion.txt", motion, TrajectoryFormat::kTum);
  o.trajectory.replay_file = (tmp.path() / "motion.txt").string();
  o.trajectory.replay_offset = {0, 0, 0};
  o.trajectory.replay_start_s = 0;
  o.duration_s = 4.0;
  sim::Simulate(o, tmp.path() / "run");
  const auto ds = OpenDataset(tmp.path() / "run");
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kMono));
  ASSERT_GT(r.tracked, 0) << (r.log.empty() ? "" : r.log.back());
  const TimeNs s0 = ds->ground_truth().value().poses.front().t_ns;  // the simulated run's clock
  // Scale-free (a line and a turn on the spot cannot be Sim(3)-aligned): positions in the
  // turn measured from the estimate at the end of the move, relative to the move's length.
  const auto at = [&](double t_s) -> const StampedPose* {
    const StampedPose* best = nullptr;
    for (const StampedPose& p : r.trajectory)
      if (!best || std::abs(p.t_ns - s0 - SecondsToNs(t_s)) < std::abs(best->t_ns - s0 - SecondsToNs(t_s))) best = &p;
    return best;
  };
  const StampedPose* first = &r.trajectory.front();
  const StampedPose* moved = at(1.5);
  ASSERT_LT(std::abs(moved->t_ns - s0 - SecondsToNs(1.5)), SecondsToNs(0.06)) << "the end of the move is not tracked";
  const double move = (moved->T_wc.translation() - first->T_wc.translation()).norm();
  ASSERT_GT(move, 0);
  int rotation_frames = 0;
  double worst = 0, turned_deg = 0;
  for (const StampedPose& p : r.trajectory) {
    if (p.t_ns - s0 <= SecondsToNs(1.6)) continue;
    ++rotation_frames;
    worst = std::max(worst, (p.T_wc.translation() - moved->T_wc.translation()).norm() / move);
    turned_deg = std::max(turned_deg, (moved->T_wc.rotation().inverse() * p.T_wc.rotation()).Log().norm() * 180 / M_PI);
  }
  std::printf("pure rotation after a 0.45 m sideways move, mono: %lld of %lld frames tracked, %d in the turn; "
              "largest displacement in the turn %.1f %% of the move (%.1f mm at the true scale), largest "
              "turn %.1f deg (true 25)\n",
              static_cast<long long>(r.tracked), static_cast<long long>(r.pairs), rotation_frames, 100 * worst,
              450 * worst, turned_deg);
  EXPECT_GT(rotation_frames, 20);  // the turn is tracked, not only lost
  EXPECT_LT(worst, 0.08);  // measured 0.052: no jump, the camera stays where it turned
  EXPECT_NEAR(turned_deg, 25.0, 2.0);  // measured 25.3
}

// A camera that does not move never initialises: reported, no poses.
TEST(MonoRun, NoParallaxIsNotInitialised) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const auto ds = OpenDataset(test::SharedDataDir() / "euroc/V1_01_easy_first95");
  SlamRunOptions o = SlamRunOptions::ForSystem(DepthSource::kMono);
  o.max_frames = 40;
  const SlamRunResult r = RunSlam(*ds, o);
  EXPECT_EQ(r.tracked, 0);
  EXPECT_TRUE(r.trajectory.empty());
  bool logged = false;
  for (const std::string& l : r.log) logged |= l.find("not initialised") != std::string::npos;
  EXPECT_TRUE(logged);
  ASSERT_FALSE(r.lost_spans.empty());
  EXPECT_NE(r.lost_spans[0].reason.find("not initialised"), std::string::npos) << r.lost_spans[0].reason;
}

// The MAV standing on the floor (real V1_01 slice): the two-view fits are skipped while
// too few matches move (mono.init_min_motion_deg), and always fitting changes nothing.
TEST(MonoRun, StandingStartSkipsTheTwoViewFits) {
  IM_REQUIRE_SHARED_DATA("euroc/V1_01_easy_first95");
  const auto ds = OpenDataset(test::SharedDataDir() / "euroc/V1_01_easy_first95");
  auto run = [&](double min_motion_deg, int* skipped) {
    SlamRunOptions o = SlamRunOptions::ForSystem(DepthSource::kMono);
    o.max_frames = 40;
    o.slam.mono.init_min_motion_deg = min_motion_deg;
    const SlamRunResult r = RunSlam(*ds, o);
    *skipped = 0;
    for (const FrameResult& f : r.frames) *skipped += f.note.find("too little motion") != std::string::npos;
    return r;
  };
  int skipped = 0, skipped_never = 0;
  const SlamRunResult r = run(0.5, &skipped);
  const SlamRunResult always = run(0.0, &skipped_never);
  EXPECT_GT(skipped, 30) << "of 40 still frames";
  EXPECT_EQ(skipped_never, 0);
  EXPECT_EQ(r.tracked, 0);
  EXPECT_EQ(always.tracked, 0);
}

}  // namespace
}  // namespace inspectmap
