// refine over synthetic keyframe maps (synthetic_scene.h): a camera circling a room 1.2
// times with odometry drift, the second lap's points duplicates of the first's (as a
// tracker without loop closure makes them). Exact truth, so the loops, their poses and
// the correction are checked against it.
#include "loop/refine.h"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>

#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "cli_runner.h"
#include "sim/simulator.h"
#include "synthetic_scene.h"
#include "support/test_support.h"
#include "util/error.h"

namespace inspectmap {
namespace {

constexpr int kPerLap = 60;

Scene MakeScene(int keyframes, bool aliased = false) {
  SceneOptions o;
  o.keyframes = keyframes;
  o.per_lap = kPerLap;
  o.aliased = aliased;
  return MakeSyntheticScene(o);
}

RefineOptions FastOptions() {
  RefineOptions o;
  o.vocabulary_training.branching = 8;
  o.vocabulary_training.depth = 3;
  o.detection.min_gap_s = 20;
  return o;
}

// Keyframe position error from keyframe `first` on [m].
double PositionRmse(const Map& m, const std::vector<SE3>& truth, size_t first = 0) {
  double s = 0;
  for (size_t k = first; k < m.keyframes.size(); ++k)
    s += (m.keyframes[k].T_world_cam.translation() - truth[k].translation()).squaredNorm();
  return std::sqrt(s / static_cast<double>(m.keyframes.size() - first));
}

TEST(Refine, ClosesTheLoopOfASecondLapAndRemovesTheDrift) {
  const Scene sc = MakeScene(72);
  const RefineResult r = RefineMap(sc.map, FastOptions());
  ASSERT_GE(r.stats.accepted, 3) << r.stats.verified << " verified";
  for (const LoopRecord& l : r.loops) {
    if (!l.accepted) continue;
    // Every loop joins the second lap to the first, and its pose is the true one (within
    // what the odometry map allows: its points carry the drift of their first observer,
    // up to 5 deg apart within the candidate's local map).
    EXPECT_GE(l.query_kf, kPerLap);
    const int64_t same = l.query_kf - kPerLap;
    EXPECT_LE(std::abs(l.match_kf - same), 3) << l.query_kf << " -> " << l.match_kf;
    const SE3 truth = sc.truth[static_cast<size_t>(l.match_kf)].inverse() * sc.truth[static_cast<size_t>(l.query_kf)];
    const SE3 err = truth.inverse() * l.match_from_query;
    EXPECT_LT(err.translation().norm(), 0.1);
    EXPECT_LT(err.rotation().Log().norm() * 180 / M_PI, 1.5);
  }
  EXPECT_GT(r.stats.fused, 100);
  // The pose graph pins the second lap to the first (its drift is removed); between the
  // loop's ends it can only spread the correction (the BA test below goes further).
  const double before = PositionRmse(sc.map, sc.truth, kPerLap), after = PositionRmse(r.map, sc.truth, kPerLap);
  EXPECT_GT(before, 0.3);
  EXPECT_LT(after, 0.2 * before) << before << " -> " << after;
  EXPECT_LT(PositionRmse(r.map, sc.truth), PositionRmse(sc.map, sc.truth));
  EXPECT_LT(r.stats.points_after, r.stats.points_before);  // the duplicates merged
  r.map.Validate();
  // Deterministic.
  const RefineResult again = RefineMap(sc.map, FastOptions());
  ASSERT_EQ(again.map.keyframes.size(), r.map.keyframes.size());
  for (size_t k = 0; k < r.map.keyframes.size(); ++k)
    EXPECT_EQ(again.map.keyframes[k].T_world_cam.translation(), r.map.keyframes[k].T_world_cam.translation());
}

TEST(Refine, GlobalBaAfterTheLoopKeepsTheCorrection) {
  const Scene sc = MakeScene(72);
  RefineOptions o = FastOptions();
  o.ba_iterations = 10;
  const RefineResult r = RefineMap(sc.map, o);
  ASSERT_GE(r.stats.accepted, 3);
  EXPECT_LT(PositionRmse(r.map, sc.truth), 0.1 * PositionRmse(sc.map, sc.truth));
  EXPECT_LT(r.stats.error_after_px, r.stats.error_before_px);
  EXPECT_GT(r.stats.ba_observations, 10000);
}

// The drift of the scene is yaw and position only: the 4-DoF graph corrects it as well
// and leaves every keyframe's roll and pitch exactly as they were.
TEST(Refine, FourDofGraphKeepsTiltAndCorrectsYawAndPosition) {
  const Scene sc = MakeScene(72);
  RefineOptions o = FastOptions();
  o.pose_graph = "4dof";
  o.ba_iterations = 0;  // the graph alone (a BA frees the tilt again)
  const RefineResult r = RefineMap(sc.map, o);
  ASSERT_GE(r.stats.accepted, 3);
  EXPECT_EQ(r.stats.pose_graph, "4dof");
  EXPECT_LT(PositionRmse(r.map, sc.truth, kPerLap), 0.2 * PositionRmse(sc.map, sc.truth, kPerLap));
  for (size_t k = 0; k < sc.map.keyframes.size(); ++k) {
    const Eigen::Matrix3d a = sc.map.keyframes[k].T_world_cam.rotation().matrix();
    const Eigen::Matrix3d b = r.map.keyframes[k].T_world_cam.rotation().matrix();
    const Eigen::Vector3d za = a.transpose() * Eigen::Vector3d::UnitZ(), zb = b.transpose() * Eigen::Vector3d::UnitZ();
    EXPECT_LT((za - zb).norm(), 1e-9) << k;  // gravity in the camera frame unchanged
  }
}

// Monocular: the odometry's scale drifts 0.4 % per keyframe (1.29 at the end); the
// Sim(3) graph takes the loop's scale and brings the second lap back, which the SE(3)
// graph cannot.
TEST(Refine, Sim3GraphCorrectsTheScaleDriftOfAMonocularMap) {
  SceneOptions so;
  so.keyframes = 72;
  so.per_lap = kPerLap;
  so.mono = true;
  so.scale_drift = 0.004;
  const Scene sc = MakeSyntheticScene(so);
  RefineOptions o = FastOptions();
  o.ba_iterations = 0;
  const RefineResult sim = RefineMap(sc.map, o);
  ASSERT_GE(sim.stats.accepted, 3);
  EXPECT_EQ(sim.stats.pose_graph, "sim3");
  // The loop's scale: the candidate's drift over the query's.
  for (const LoopRecord& l : sim.loops) {
    if (!l.accepted) continue;
    const double expected = (1.0 + 0.004 * static_cast<double>(l.match_kf)) / (1.0 + 0.004 * static_cast<double>(l.query_kf));
    EXPECT_NEAR(l.scale, expected, 0.03) << l.query_kf;
  }
  o.pose_graph = "se3";
  const RefineResult se3 = RefineMap(sc.map, o);
  const double before = PositionRmse(sc.map, sc.truth, kPerLap);
  const double after_sim = PositionRmse(sim.map, sc.truth, kPerLap), after_se3 = PositionRmse(se3.map, sc.truth, kPerLap);
  EXPECT_LT(after_sim, 0.2 * before) << before << " -> sim3 " << after_sim << ", se3 " << after_se3;
  EXPECT_LT(after_sim, after_se3);
  RecordProperty("second_lap_rmse_m", fmt::format("before {:.3f} sim3 {:.3f} se3 {:.3f}", before, after_sim, after_se3));
}

TEST(Refine, WithoutARevisitNoLoopIsAcceptedAndTheBaRunsOnlyWhenAsked) {
  {
    const RefineResult kept = RefineMap(MakeScene(50).map, FastOptions());
    EXPECT_EQ(kept.stats.accepted, 0);
    EXPECT_EQ(kept.stats.ba_observations, 0);  // the tracked map is kept
  }
  const Scene sc = MakeScene(50);  // less than one lap
  RefineOptions o = FastOptions();
  o.ba_without_loops = true;
  o.ba_iterations = 10;
  const RefineResult r = RefineMap(sc.map, o);
  EXPECT_EQ(r.stats.accepted, 0);
  EXPECT_LT(r.stats.error_after_px, r.stats.error_before_px);
  EXPECT_EQ(r.map.keyframes.size(), 50u);
}

TEST(Refine, AliasedPlacesPassTheScoreButFailTheGeometry) {
  const Scene sc = MakeScene(72, /*aliased=*/true);
  const RefineResult r = RefineMap(sc.map, FastOptions());
  EXPECT_EQ(r.stats.accepted, 0);
  ASSERT_GT(r.stats.verified, 0);  // candidates reached verification ...
  for (const LoopRecord& l : r.loops) EXPECT_FALSE(l.reason.empty());  // ... and were rejected with a reason
}

TEST(Refine, CorrectTrajectoryMovesFramesWithTheirKeyframes) {
  Map before, after;
  MapKeyframe a, b;
  a.id = 0, a.t_ns = 0;
  b.id = 1, b.t_ns = 10;
  before.keyframes = {a, b};
  a.T_world_cam = SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  b.T_world_cam = SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(3, 0, 0));
  after.keyframes = {a, b};
  Trajectory t;
  for (int64_t s : {-5, 0, 5, 10, 20}) {
    TrajectoryPose p;
    p.t_ns = s;
    t.poses.push_back(p);
  }
  const Trajectory c = CorrectTrajectory(t, before, after);
  EXPECT_NEAR(c.poses[0].world_from_body.translation().x(), 1, 1e-12);  // before the first: its correction
  EXPECT_NEAR(c.poses[2].world_from_body.translation().x(), 2, 1e-12);  // halfway: interpolated
  EXPECT_NEAR(c.poses[4].world_from_body.translation().x(), 3, 1e-12);  // after the last: its correction
}

// Every linear solver of the global BA reaches the same solution on the looped room
// (iterative Schur is what large maps get by default).
TEST(Refine, EveryBaSolverReachesTheSameSolution) {
  const Scene sc = MakeScene(72);
  std::vector<RefineResult> results;
  for (const char* solver : {"dense_schur", "sparse_schur", "iterative_schur"}) {
    RefineOptions o = FastOptions();
    o.ba_iterations = 10;
    o.ba_solver = solver;
    results.push_back(RefineMap(sc.map, o));
    EXPECT_LT(PositionRmse(results.back().map, sc.truth), 0.1 * PositionRmse(sc.map, sc.truth)) << solver;
  }
  for (size_t i = 1; i < results.size(); ++i) {
    EXPECT_NEAR(results[i].stats.error_after_px, results[0].stats.error_after_px, 1e-4);
    // (Measured: 0 for sparse Schur, 0.07 mm for iterative Schur, of 4.2 mm.)
    EXPECT_NEAR(PositionRmse(results[i].map, sc.truth), PositionRmse(results[0].map, sc.truth), 5e-4);
    double worst = 0;
    for (size_t k = 0; k < sc.truth.size(); ++k)
      worst = std::max(worst, (results[i].map.keyframes[k].T_world_cam.translation() -
                               results[0].map.keyframes[k].T_world_cam.translation()).norm());
    EXPECT_LT(worst, 2e-3) << "solver " << i;
  }
}

TEST(Refine, BadInputIsOneLine) {
  EXPECT_THROW(RefineMap(Map{}, FastOptions()), InputError);
  RefineOptions o = FastOptions();
  o.verify.min_inliers = 2;
  EXPECT_THROW(o.Check(), InputError);
  o = FastOptions();
  o.ba_solver = "cholesky";
  EXPECT_THROW(o.Check(), InputError);
  // A map without descriptors whose images are missing.
  Scene sc = MakeScene(3);
  for (MapKeyframe& k : sc.map.keyframes) k.descriptors.clear(), k.image_path = "missing.png";
  try {
    RefineMap(sc.map, FastOptions());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("image cannot be read"), std::string::npos) << e.what();
  }
}

// A BA that does not meet the error bound is refused: the refine fails with the reason
// (the CLI then exits 1 and writes nothing, so the previous map stays).
TEST(Refine, ARefusedBaFailsWithTheReason) {
  RefineOptions o = FastOptions();
  o.max_error_growth = 0.01;  // demands the error to fall 100x: no BA does that here
  try {
    RefineMap(MakeScene(72).map, o);
    ADD_FAILURE() << "no error";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("global BA diverged"), std::string::npos) << e.what();
  }
}

TEST(RefineCli, WritesTheRunFolderAndRejectsBadVocabularies) {
  test::TempDir dir;
  const Scene sc = MakeScene(72);
  std::filesystem::create_directories(dir / "run");
  WriteMap(sc.map, dir / "run" / "map.bin");
  {
    std::ofstream t(dir / "run" / "trajectory.txt");
    for (const MapKeyframe& k : sc.map.keyframes) {
      const SE3& T = k.T_world_cam;
      const Eigen::Quaterniond& q = T.quaternion();
      t << k.t_ns / 1e9 << " " << T.translation().x() << " " << T.translation().y() << " " << T.translation().z()
        << " " << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
    }
  }
  const std::string run = (dir / "run").string(), out = (dir / "out").string();
  const test::CliResult ok = test::RunCli("refine --run " + run + " --out " + out +
                                          " --set vocabulary_training.depth=3 --set detection.min_gap_s=20");
  ASSERT_EQ(ok.code, 0) << ok.out;
  for (const char* f : {"trajectory.txt", "trajectory_odometry.txt", "keyframes.txt", "map.bin", "loops.csv",
                        "bow_scores.csv", "summary.json", "config.yaml", "log.txt"})
    EXPECT_TRUE(std::filesystem::exists(dir / "out" / f)) << f;
  EXPECT_NO_THROW(ReadMap(dir / "out" / "map.bin"));
  // A truncated vocabulary: one line naming the file, exit 2, no output folder.
  std::ofstream(dir / "vocab.bin", std::ios::binary) << std::string("IMVOCAB\0\1\0", 10);
  const test::CliResult bad =
      test::RunCli("refine --run " + run + " --out " + (dir / "out2").string() + " --vocabulary " + (dir / "vocab.bin").string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  EXPECT_NE(bad.out.find("vocab.bin"), std::string::npos) << bad.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "out2"));
  // A run folder without a map.
  const test::CliResult none = test::RunCli("refine --run " + dir.path().string() + " --out " + (dir / "o3").string());
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.out.find("map.bin"), std::string::npos) << none.out;
  // A refused BA: exit 1 with the reason, no output folder.
  const test::CliResult refused = test::RunCli("refine --run " + run + " --out " + (dir / "o4").string() +
                                               " --set vocabulary_training.depth=3 --set detection.min_gap_s=20"
                                               " --set max_error_growth=0.01");
  EXPECT_EQ(refused.code, 1) << refused.out;
  EXPECT_NE(refused.out.find("diverged"), std::string::npos) << refused.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "o4"));
  // vocab train on no images.
  EXPECT_EQ(test::RunCli("vocab train --images " + (dir / "nothing").string() + " --out " + (dir / "v.bin").string()).code, 2);
}

}  // namespace
}  // namespace inspectmap

namespace inspectmap {
namespace {

// A visual-wheel run's global BA holds its keyframes with the wheel factors, its data set
// read again (slam/saved_run_wheels.h): a short simulated corridor drive tracked by
// wheel-RGB-D and refined without loop search (the BA alone).
TEST(RefineCli, AVisualWheelRunsBaHasItsWheelFactors) {
  test::TempDir dir;
  sim::ScenarioOptions o = sim::LoadScenario(std::filesystem::path(INSPECTMAP_SOURCE_DIR) / "configs/sim/corridor_robot.yaml");
  o.trajectory.drive = {0, 0, 1, 0.5, 0, 6, 0, 45, 4, 0.5, 0, 3};
  o.duration_s = 9.0;
  o.camera.rate_hz = 10;
  sim::Simulate(o, dir / "ds");
  const std::string run = (dir / "run").string();
  ASSERT_EQ(test::RunCli("track --dataset " + (dir / "ds").string() + " --out " + run + " --system wheel-rgbd --quiet").code, 0);
  const test::CliResult r = test::RunCli("refine --run " + run + " --out " + (dir / "ref").string() +
                                         " --set loops=false --set vocabulary_training.depth=3 --quiet");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(dir / "ref" / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  const Map map = ReadMap(dir / "run" / "map.bin");
  EXPECT_EQ(summary["refine"]["ba"]["wheel_factors"].get<int>(), static_cast<int>(map.keyframes.size()) - 1)
      << summary.dump(1);
  // inspectmap merge reads them too: the run merged with itself (in its own frame) holds
  // the second copy's keyframe steps by their wheel factors (the first, the reference, is
  // held fixed and needs none).
  const test::CliResult m = test::RunCli("merge " + run + " " + run + " --out " + (dir / "merged").string() +
                                         " --set alignment=none --set vocabulary_training.depth=3 --quiet");
  ASSERT_EQ(m.code, 0) << m.out;
  std::ifstream min(dir / "merged" / "summary.json");
  const nlohmann::json merged = nlohmann::json::parse(min);
  EXPECT_EQ(merged["merge"]["ba"]["wheel_factors"].get<int>(), static_cast<int>(map.keyframes.size()) - 1)
      << merged.dump(1);
  EXPECT_EQ(merged["merge"]["ba"]["odometry_priors"].get<int>(), 0);
  // Its data set gone: the BA runs without the wheels and says so.
  std::filesystem::rename(dir / "ds", dir / "ds_moved");
  const test::CliResult w = test::RunCli("refine --run " + run + " --out " + (dir / "ref2").string() +
                                         " --set loops=false --set vocabulary_training.depth=3");
  EXPECT_EQ(w.code, 0) << w.out;
  EXPECT_NE(w.out.find("without its wheels"), std::string::npos) << w.out;
}

}  // namespace
}  // namespace inspectmap
