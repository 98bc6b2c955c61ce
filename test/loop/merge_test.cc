// inspectmap merge (lib/loop/merge.h): two simulated runs over the office desk (the map's
// path and a later one: another path, darker, objects moved) merged into one map; their
// ground truths share the simulator's frame, so the second run's alignment is checked
// against the truth. Also: a run of another place is left out with its reason, another
// camera is refused, and the command line end to end.
#include "loop/merge.h"

#include <gtest/gtest.h>

#include "cli_runner.h"
#include "eval/evaluate.h"
#include "sim/simulator.h"
#include "slam/slam_run.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

class TwoRuns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    const fs::path configs = fs::path(INSPECTMAP_SOURCE_DIR) / "configs/sim";
    sim::ScenarioOptions a = sim::LoadScenario(configs / "office_desk_handheld.yaml");
    a.duration_s = 3.0;
    sim::Simulate(a, dir_->path() / "a");
    sim::ScenarioOptions b = sim::LoadScenario(configs / "office_desk_revisit.yaml");
    b.trajectory.waypoints = {-0.2, -0.75, 1.45, 80, -0.7, -0.55, 1.45, 65, -0.4, -0.65, 1.5, 75, -0.1, -0.7, 1.45, 85};
    b.duration_s = 3.0;
    sim::Simulate(b, dir_->path() / "b");
    for (const char* r : {"a", "b"}) {
      const auto ds = OpenDataset(dir_->path() / r);
      const SlamRunOptions o = SlamRunOptions::ForSystem(DepthSource::kDepthImage);
      const SlamRunResult run = RunSlam(*ds, o);
      fs::create_directories(dir_->path() / (std::string(r) + "_run"));
      WriteSlamRun(run, o, dir_->path() / (std::string(r) + "_run"));
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static Map MapOf(const char* r) { return ReadMap(dir_->path() / (std::string(r) + "_run") / "map.bin"); }
  static Trajectory TrackOf(const char* r) {
    return ReadTrajectory(dir_->path() / (std::string(r) + "_run") / "trajectory.txt");
  }
  static Trajectory Truth(const char* r) { return ReadTrajectory(dir_->path() / r / "groundtruth.txt"); }
  static test::TempDir* dir_;
};
test::TempDir* TwoRuns::dir_ = nullptr;

TEST_F(TwoRuns, MergesTheSecondRunIntoTheFirstsFrame) {
  const Map a = MapOf("a"), b = MapOf("b");
  const MergeResult r = MergeMaps({a, b}, {"a", "b"}, {{}, {}}, MergeOptions{});
  ASSERT_EQ(r.runs.size(), 2u);
  ASSERT_TRUE(r.runs[1].merged) << r.runs[1].reason;
  EXPECT_GE(r.runs[1].agreeing, r.runs[1].keyframes * 3 / 4);
  EXPECT_GT(r.runs[1].fused, 100);
  EXPECT_EQ(r.map.keyframes.size(), a.keyframes.size() + b.keyframes.size());
  EXPECT_LT(r.map.points.size(), a.points.size() + b.points.size());
  EXPECT_NO_THROW(r.map.Validate());
  // The global BA (on by default) lowers the fused map's reprojection error, holds run
  // a's keyframes (the reference frame) and keeps run b's steps by odometry priors.
  EXPECT_LT(r.error_after_px, r.error_before_px);
  EXPECT_GT(r.ba_observations, 1000);
  EXPECT_EQ(r.odometry_priors, static_cast<int>(b.keyframes.size()) - 1);  // run b's steps (a is held)
  for (size_t i = 0; i < a.keyframes.size(); ++i)
    EXPECT_EQ(r.map.keyframes[i].T_world_cam.translation(), a.keyframes[i].T_world_cam.translation());
  MergeOptions no_ba;
  no_ba.ba_iterations = 0;
  const MergeResult plain = MergeMaps({a, b}, {"a", "b"}, {{}, {}}, no_ba);
  EXPECT_DOUBLE_EQ(plain.error_after_px, plain.error_before_px);
  EXPECT_EQ(plain.odometry_priors, 0);
  // Run b's keyframes moved by the BA (the merged routes differ).
  double moved_m = 0;
  for (size_t i = a.keyframes.size(); i < r.map.keyframes.size(); ++i)
    moved_m = std::max(moved_m, (r.map.keyframes[i].T_world_cam.translation() -
                                 plain.map.keyframes[i].T_world_cam.translation()).norm());
  EXPECT_GT(moved_m, 1e-5);
  // Run b's route in the merged frame against its truth, with run a's alignment to the
  // world: as good as run a's own (~1 mm).
  EvalOptions se3;
  se3.align = "se3";
  const Sim3 world_from_map = Evaluate(Truth("a"), TrackOf("a"), se3).ref_from_est;
  EvalOptions fixed;
  fixed.align = "fixed";
  const Eigen::Quaterniond q = world_from_map.quaternion();
  const Eigen::Vector3d t = world_from_map.translation();
  fixed.fixed_alignment = {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
  const double ate = Evaluate(Truth("b"), MergedRoute(TrackOf("b"), r.runs[1], r.map), fixed).ate_trans_m.rmse;
  std::printf("merged: %d of %d keyframes agree, %d points fused, route b ATE %.4f m, BA %.3f -> %.3f px\n",
              r.runs[1].agreeing, r.runs[1].keyframes, r.runs[1].fused, ate, r.error_before_px, r.error_after_px);
  EXPECT_LT(ate, 0.005);  // measured 0.0029 m
}

// alignment: none merges a run that is in the map's frame already (a localised run's
// extension/) as it is, fusing the points where the two overlap.
TEST_F(TwoRuns, RunsInTheMapsFrameAreMergedAsTheyAre) {
  const Map a = MapOf("a");
  Map shifted = a;  // a's own map moved by 3 cm: the given alignment is kept, not fitted
  const Eigen::Vector3d shift(0.03, 0, 0);
  for (MapKeyframe& k : shifted.keyframes)
    k.T_world_cam = SE3(k.T_world_cam.rotation(), k.T_world_cam.translation() + shift);
  for (MapPoint& p : shifted.points) p.position += shift;
  MergeOptions o;
  o.alignment = "none";
  o.ba_iterations = 0;
  const MergeResult r = MergeMaps({a, shifted}, {"a", "a_shifted"}, {{}, {}}, o);
  ASSERT_TRUE(r.runs[1].merged) << r.runs[1].reason;
  EXPECT_DOUBLE_EQ(r.runs[1].map_from_run.translation().norm(), 0.0);
  EXPECT_DOUBLE_EQ(r.runs[1].map_from_run.scale(), 1.0);
  EXPECT_EQ(r.map.keyframes.size(), 2 * a.keyframes.size());
  EXPECT_NEAR(r.map.keyframes[a.keyframes.size()].T_world_cam.translation().x(),
              a.keyframes[0].T_world_cam.translation().x() + 0.03, 1e-9);
  EXPECT_GT(r.runs[1].fused, 100);
  MergeOptions bad;
  bad.alignment = "identity";
  EXPECT_THROW(MergeMaps({a, shifted}, {"a", "b"}, {{}, {}}, bad), InputError);
}

TEST_F(TwoRuns, AnotherPlaceIsLeftOutAndAnotherCameraRefused) {
  // A run of another place with the desk's camera: the corridor world seen through it.
  test::TempDir t;
  sim::ScenarioOptions c = sim::LoadScenario(fs::path(INSPECTMAP_SOURCE_DIR) / "configs/sim/office_desk_handheld.yaml");
  c.world = (fs::path(INSPECTMAP_SOURCE_DIR) / "configs/sim/worlds/corridor.yaml").string();
  c.trajectory.profile = "ground_robot";
  c.duration_s = 3.0;
  c.camera.rate_hz = 10;
  sim::Simulate(c, t.path() / "c");
  const auto ds = OpenDataset(t.path() / "c");
  const SlamRunResult other = RunSlam(*ds, SlamRunOptions::ForSystem(DepthSource::kDepthImage));
  ASSERT_GT(other.map.keyframes.size(), 1u);
  const MergeResult r = MergeMaps({MapOf("a"), other.map}, {"a", "c"}, {{}, {}}, MergeOptions{});
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_FALSE(r.runs[1].merged);
  EXPECT_NE(r.runs[1].reason.find("agree"), std::string::npos) << r.runs[1].reason;
  EXPECT_EQ(r.map.keyframes.size(), MapOf("a").keyframes.size());
  Map b = MapOf("b");
  for (MapCamera& cam : b.cameras) cam.fx *= 1.2;
  try {
    MergeMaps({MapOf("a"), b}, {"a", "b"}, {{}, {}}, MergeOptions{});
    FAIL() << "another camera was merged";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("another camera"), std::string::npos) << e.what();
  }
}

TEST_F(TwoRuns, CommandLineWritesTheMergedMapAndRoutes) {
  test::TempDir t;
  const std::string a = (dir_->path() / "a_run").string(), b = (dir_->path() / "b_run").string();
  test::CliResult r = test::RunCli("merge " + a + " " + b + " --out " + (t.path() / "m").string());
  ASSERT_EQ(r.code, 0) << r.out;
  for (const char* f : {"map.bin", "trajectory.txt", "routes/0.txt", "routes/1.txt", "merge.csv", "summary.json",
                        "config.yaml", "log.txt"})
    EXPECT_TRUE(fs::exists(t.path() / "m" / f)) << f;
  EXPECT_NO_THROW(ReadMap(t.path() / "m/map.bin").Validate());
  // The merged map exports like any run's, both routes on its grid.
  r = test::RunCli("export --run " + (t.path() / "m").string() + " --to grid --route " +
                   (t.path() / "m/routes/1.txt").string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_TRUE(fs::exists(t.path() / "m/export/grid.png"));
  // One map alone is a usage error.
  r = test::RunCli("merge " + a + " --out " + (t.path() / "m2").string());
  EXPECT_EQ(r.code, 2) << r.out;
}

}  // namespace
}  // namespace inspectmap
