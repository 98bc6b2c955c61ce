// The RGB-D system end to end on a short simulated office-desk run (exact ground
// truth) and on the real TUM fr1/xyz slice; loss and recovery; bad inputs.
#include "slam/slam_run.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "eval/evaluate.h"
#include "io/dataset.h"
#include "io/trajectory.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace inspectmap {
namespace {

namespace fs = std::filesystem;

fs::path SourceDir() { return fs::path(INSPECTMAP_SOURCE_DIR); }

double AteRmse(const Trajectory& ref, const SlamRunResult& r) {
  EvalOptions eo;
  eo.align = "se3";
  return Evaluate(ref, ToTrajectory(r.trajectory), eo).ate_trans_m.rmse;
}

// Position RMSE with the estimate anchored at its first pose (no fitted alignment:
// a 1.5 s sweep is too short and straight for one), so drift counts in full.
double AnchoredRmse(const Trajectory& ref, const SlamRunResult& r) {
  if (r.trajectory.empty()) return 1e9;
  const auto g0 = ref.PoseAt(r.trajectory.front().t_ns);
  if (!g0) return 1e9;
  const SE3 ref_from_est = *g0 * r.trajectory.front().T_wc.inverse();
  double sum = 0;
  for (const StampedPose& p : r.trajectory) {
    const auto g = ref.PoseAt(p.t_ns);
    if (!g) return 1e9;
    sum += ((ref_from_est * p.T_wc).translation() - g->translation()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(r.trajectory.size()));
}

// 1.5 s (46 frames) of the shipped hand-held office-desk scenario, rendered once.
class SimulatedDesk : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir();
    sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/office_desk_handheld.yaml");
    o.duration_s = 1.5;
    sim::Simulate(o, dir_->path() / "run");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  // A copy of the simulated run that a test may damage.
  fs::path Copy(const std::string& name) const {
    const fs::path out = tmp_ / name;
    fs::copy(dir_->path() / "run", out, fs::copy_options::recursive);
    return out;
  }
  static std::vector<std::string> Lines(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::string> lines;
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
  }
  // Image files of rgb.txt / depth.txt data lines, in order.
  static std::vector<fs::path> Files(const fs::path& run, const std::string& list) {
    std::vector<fs::path> files;
    for (const std::string& l : Lines(run / list)) {
      if (l.empty() || l[0] == '#') continue;
      std::istringstream s(l);
      std::string t, f;
      s >> t >> f;
      files.push_back(run / f);
    }
    return files;
  }
  SlamRunResult Run(const fs::path& run) const {
    const auto ds = OpenDataset(run);
    return RunSlam(*ds, SlamRunOptions{});
  }
  Trajectory GroundTruth() const { return ReadTrajectory(dir_->path() / "run/groundtruth.txt"); }

  static test::TempDir* dir_;
  test::TempDir tmp_;
};
test::TempDir* SimulatedDesk::dir_ = nullptr;

TEST_F(SimulatedDesk, TracksEveryFrameWithMillimetreAccuracy) {
  const SlamRunResult r = Run(dir_->path() / "run");
  EXPECT_EQ(r.pairs, 46);
  EXPECT_EQ(r.tracked, 46);
  EXPECT_EQ(r.lost, 0);
  EXPECT_GE(r.map.keyframes.size(), 2u);
  EXPECT_GT(r.map.points.size(), 500u);
  EXPECT_NO_THROW(r.map.Validate());
  const double ate = AnchoredRmse(GroundTruth(), r);
  std::printf("simulated office desk, 46 frames: ATE %.5f m, %zu keyframes, %zu points\n", ate,
              r.map.keyframes.size(), r.map.points.size());
  EXPECT_LT(ate, 0.002);  // measured 0.0012
}

TEST_F(SimulatedDesk, Deterministic) {
  const SlamRunResult a = Run(dir_->path() / "run");
  const SlamRunResult b = Run(dir_->path() / "run");
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(a.trajectory[i].T_wc.translation(), b.trajectory[i].T_wc.translation());
    EXPECT_EQ(a.trajectory[i].T_wc.quaternion().coeffs(), b.trajectory[i].T_wc.quaternion().coeffs());
  }
  EXPECT_EQ(a.map.points.size(), b.map.points.size());
}

TEST_F(SimulatedDesk, BlackOutIsLostThenRecovered) {
  const fs::path run = Copy("blackout");
  const auto rgb = Files(run, "rgb.txt");
  const auto depth = Files(run, "depth.txt");
  for (int k = 15; k < 20; ++k) {  // five frames of black images without depth
    cv::imwrite(rgb[k].string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(0)));
    cv::imwrite(depth[k].string(), cv::Mat(480, 640, CV_16U, cv::Scalar::all(0)));
  }
  const SlamRunResult r = Run(run);
  ASSERT_EQ(r.lost_spans.size(), 1u);
  EXPECT_EQ(r.lost_spans[0].first_index, 15);
  EXPECT_EQ(r.lost_spans[0].last_index, 19);
  EXPECT_EQ(r.lost, 5);
  EXPECT_EQ(r.relocalised, 1);
  EXPECT_EQ(r.tracked, 41);
  // No pose is invented for the lost frames.
  ASSERT_EQ(r.trajectory.size(), 41u);
  for (const StampedPose& p : r.trajectory) EXPECT_TRUE(p.index < 15 || p.index >= 20);
  EXPECT_LT(AnchoredRmse(GroundTruth(), r), 0.004);
  bool logged = false;
  for (const std::string& l : r.log) logged |= l.find("lost: frames 15..19") != std::string::npos;
  EXPECT_TRUE(logged);
}

TEST_F(SimulatedDesk, OverexposedFramesAreLost) {
  const fs::path run = Copy("white");
  const auto rgb = Files(run, "rgb.txt");
  for (int k = 30; k < 33; ++k) cv::imwrite(rgb[k].string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(255)));
  const SlamRunResult r = Run(run);
  ASSERT_EQ(r.lost_spans.size(), 1u);
  EXPECT_EQ(r.lost_spans[0].first_index, 30);
  EXPECT_EQ(r.lost_spans[0].last_index, 32);
  EXPECT_EQ(r.tracked, 43);
}

TEST_F(SimulatedDesk, StartWithoutTextureInitialisesLater) {
  const fs::path run = Copy("late");
  const auto rgb = Files(run, "rgb.txt");
  for (int k = 0; k < 10; ++k) cv::imwrite(rgb[k].string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(90)));
  const SlamRunResult r = Run(run);
  ASSERT_FALSE(r.frames.empty());
  for (int k = 0; k < 10; ++k) EXPECT_FALSE(r.frames[k].tracked);
  EXPECT_TRUE(r.frames[10].initialised);
  EXPECT_EQ(r.tracked, 36);
  EXPECT_EQ(r.trajectory.front().index, 10);
}

TEST_F(SimulatedDesk, AllZeroOrSaturatedDepthNeverInitialises) {
  for (uint16_t value : {uint16_t{0}, uint16_t{65535}}) {
    const fs::path run = Copy("depth" + std::to_string(value));
    for (const fs::path& d : Files(run, "depth.txt"))
      cv::imwrite(d.string(), cv::Mat(480, 640, CV_16U, cv::Scalar::all(value)));
    const SlamRunResult r = Run(run);
    EXPECT_EQ(r.tracked, 0) << value;
    EXPECT_TRUE(r.trajectory.empty()) << value;
    ASSERT_EQ(r.lost_spans.size(), 1u) << value;
    EXPECT_NE(r.lost_spans[0].reason.find("not initialised"), std::string::npos) << r.lost_spans[0].reason;
  }
}

TEST_F(SimulatedDesk, FramesWithoutDepthPartnerAreSkippedAndCounted) {
  const fs::path run = Copy("nodepth");
  std::vector<std::string> lines = Lines(run / "depth.txt");
  std::ofstream out(run / "depth.txt");
  int data = 0;
  for (const std::string& l : lines) {
    const bool is_data = !l.empty() && l[0] != '#';
    if (is_data && data >= 20 && data < 24) {
      ++data;
      continue;  // four depth images gone
    }
    data += is_data;
    out << l << "\n";
  }
  out.close();
  const SlamRunResult r = Run(run);
  EXPECT_EQ(r.pairs, 42);
  EXPECT_EQ(r.colour_without_depth, 4);
  EXPECT_EQ(r.tracked, 42);
}

TEST_F(SimulatedDesk, DroppedAndTruncatedImagesAreReported) {
  const fs::path run = Copy("dropped");
  const auto rgb = Files(run, "rgb.txt");
  fs::remove(rgb[12]);  // listed but missing
  {
    // Truncated PNG: keep the first 2000 bytes.
    std::ifstream in(rgb[25], std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    in.close();
    std::ofstream o(rgb[25], std::ios::binary | std::ios::trunc);
    o.write(bytes.data(), 2000);
  }
  // A depth image of another size than the camera (320x240 for 640x480).
  const auto depth = Files(run, "depth.txt");
  cv::imwrite(depth[30].string(), cv::Mat(240, 320, CV_16U, cv::Scalar::all(5000)));
  const auto ds = OpenDataset(run);
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions{});
  EXPECT_GE(r.unreadable, 1);
  EXPECT_FALSE(r.frames.empty());
  bool truncated_logged = false;
  for (const std::string& l : r.log)
    truncated_logged |= l.find(rgb[25].filename().string()) != std::string::npos;
  EXPECT_TRUE(truncated_logged);
  bool size_logged = false;
  for (const std::string& l : r.log)
    size_logged |= l.find(depth[30].filename().string()) != std::string::npos &&
                   l.find("depth image is 320x240, the camera 640x480") != std::string::npos;
  EXPECT_TRUE(size_logged);
  EXPECT_EQ(r.unreadable, 2);  // the truncated colour image and the wrong-size depth
  EXPECT_GE(r.tracked, 42);
}

TEST(RgbdRun, RejectsDatasetWithoutDepth) {
  test::TempDir tmp;
  sim::ScenarioOptions o = sim::LoadScenario(SourceDir() / "configs/sim/office_desk_handheld.yaml");
  o.duration_s = 0.2;
  o.depth.enabled = false;
  sim::Simulate(o, tmp.path() / "run");
  EXPECT_THROW(
      {
        const auto ds = OpenDataset(tmp.path() / "run");
        RunSlam(*ds, SlamRunOptions{});
      },
      InputError);
}

TEST(RgbdRun, RealTumFr1XyzSlice) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_xyz");
  const fs::path dir = test::SharedDataDir() / "tum/rgbd_dataset_freiburg1_xyz";
  const auto ds = OpenDataset(dir);
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions{});
  EXPECT_EQ(r.pairs, 32);
  EXPECT_EQ(r.tracked, 32);
  const double ate = AteRmse(ReadTrajectory(dir / "groundtruth.txt"), r);
  std::printf("TUM fr1/xyz slice: ATE %.5f m (ORB-SLAM3 on the same frames: 0.0054 m)\n", ate);
  EXPECT_LT(ate, 0.0055);  // measured 0.00517 with the defaults (0.00498 with the dense alignment)
}

TEST(RgbdRun, RealTumFr1DeskSlice) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_desk");
  const fs::path dir = test::SharedDataDir() / "tum/rgbd_dataset_freiburg1_desk";
  const auto ds = OpenDataset(dir);
  const SlamRunResult r = RunSlam(*ds, SlamRunOptions{});
  EXPECT_EQ(r.tracked, static_cast<int64_t>(r.pairs));
  const double ate = AteRmse(ReadTrajectory(dir / "groundtruth.txt"), r);
  std::printf("TUM fr1/desk slice: ATE %.5f m\n", ate);
  // Measured 0.00319 with the defaults (the dense alignment off: it loses on the replays
  // of real TUM motion, docs/rgbd.md); 0.00147 with it (the next test).
  EXPECT_LT(ate, 0.0036);
}

// The dense alignment (an option, off by default) is used when on and helps on the
// 9-frame fr1/desk slice, the one case of the validation suite where it wins.
TEST(RgbdRun, DenseAlignmentIsUsedAndHelpsOnFr1Desk) {
  IM_REQUIRE_SHARED_DATA("tum/rgbd_dataset_freiburg1_desk");
  const fs::path dir = test::SharedDataDir() / "tum/rgbd_dataset_freiburg1_desk";
  const auto ds = OpenDataset(dir);
  const Trajectory gt = ReadTrajectory(dir / "groundtruth.txt");
  SlamRunOptions sparse, dense;
  sparse.slam.dense.enabled = false;
  dense.slam.dense.enabled = true;
  const SlamRunResult with = RunSlam(*ds, dense);
  const SlamRunResult without = RunSlam(*ds, sparse);
  int refined = 0;
  for (const FrameResult& f : with.frames) refined += f.dense_points > 1000;
  for (const FrameResult& f : without.frames) EXPECT_EQ(f.dense_points, 0);
  EXPECT_GE(refined, 7);  // every frame after the first (8 of 9) aligns ~3000 samples
  const double a = AteRmse(gt, with), b = AteRmse(gt, without);
  std::printf("fr1/desk slice: ATE %.5f m with the dense alignment, %.5f m without\n", a, b);
  EXPECT_LT(a, 0.6 * b);
}

}  // namespace
}  // namespace inspectmap
