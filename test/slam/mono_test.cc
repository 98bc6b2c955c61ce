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
  std::printf("real KITTI 07 slice, mono: ATE %.4f m (sim3, scale %.3f) over %lld of 160 frames, %zu keyframes, "
              "%zu points (ORB-SLAM3 mono keyframes: 0.325 m)\n",
              e.ate_trans_m.rmse, e.scale, static_cast<long long>(r.tracked), r.map.keyframes.size(),
              r.map.points.size());
  EXPECT_GE(r.tracked, 158);
  EXPECT_LT(e.ate_trans_m.rmse, 0.31);  // measured 0.287; ORB-SLAM3 0.325 on its keyframes
}

// 6 s of the real V1_01_easy motion from 10 s in, cam0 of the simulated stereo rig.
TEST(MonoRun, SimulatedViconReplay) {
  test::TempDir tmp;
  sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/vicon_room_stereo.yaml");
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
  EXPECT_LT(e.ate_trans_m.rmse, 0.04);  // measured 0.027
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

}  // namespace
}  // namespace inspectmap
